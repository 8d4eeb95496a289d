"""The library uses torch and Optuna through their public API only: no ``torch._…`` ops, no ``torch.ops.aten``
dispatcher calls, no ``torch._…``/``optuna._…`` modules, no Optuna ``Study``/``Trial`` internals.

A static check over every module of ``sb3_hier`` (benchmarks and tests may use anything): private calls break
without notice between releases; the closed-form log-likelihood of the relabeling (``common/log_likelihood.py``) is
pinned to public ops by this test.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "sb3_hier"
#: modules whose private names the library must not touch
CHECKED = ("torch", "optuna")
#: Optuna internals reached through objects rather than modules (``study._storage``, ``frozen_trial._trial_id``)
OPTUNA_INTERNALS = {"_storage", "_study_id", "_trial_id", "_thread_local", "_cached_frozen_trial"}


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _checked_module(module: str) -> bool:
    return module.split(".")[0] in CHECKED


def _chain(node: ast.expr) -> list[str] | None:
    """``a.b.c`` as ``["a", "b", "c"]``; ``None`` when the chain does not start at a plain name."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    return [node.id, *reversed(parts)]


def private_uses(source: str) -> list[str]:
    """Private torch/Optuna API in ``source``, one ``line: what`` entry per use.

    :param source: Python source code.
    """
    tree = ast.parse(source)
    aliases: dict[str, str] = {}  # local name -> the torch/optuna module it is bound to
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if _checked_module(alias.name):
                    if any(_private(part) for part in alias.name.split(".")):
                        found.append(f"{node.lineno}: import {alias.name}")
                    local = alias.asname or alias.name.split(".")[0]
                    aliases[local] = alias.name if alias.asname else local
        elif isinstance(node, ast.ImportFrom) and node.module and _checked_module(node.module):
            if any(_private(part) for part in node.module.split(".")):
                found.append(f"{node.lineno}: from {node.module} import ...")
            for alias in node.names:
                if _private(alias.name):
                    found.append(f"{node.lineno}: from {node.module} import {alias.name}")
                aliases[alias.asname or alias.name] = f"{node.module}.{alias.name}"
    attributes = [node for node in ast.walk(tree) if isinstance(node, ast.Attribute)]
    inner = {id(node.value) for node in attributes}  # ``th.ops`` inside ``th.ops.aten``: the whole chain is checked once
    for node in attributes:
        chain = _chain(node)
        if chain is not None and chain[0] in aliases and id(node) not in inner:
            full = [*aliases[chain[0]].split("."), *chain[1:]]
            if full[0] == "torch" and len(full) > 1 and full[1] == "ops":
                found.append(f"{node.lineno}: {'.'.join(chain)} (torch.ops: the operator dispatcher)")
            elif any(_private(part) for part in chain[1:]):
                found.append(f"{node.lineno}: {'.'.join(chain)}")
        elif node.attr in OPTUNA_INTERNALS and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")):
            found.append(f"{node.lineno}: .{node.attr} (Optuna internals)")
    return sorted(set(found), key=lambda entry: int(entry.split(":")[0]))


@pytest.mark.parametrize(
    "source",
    [
        "import torch as th\nth._foreach_add_(xs, 1)",
        "import torch\ntorch._fused_adam_(ps)",
        "import torch as th\nth.ops.aten.threshold_backward(g, a, 0.0)",
        "import torch\ntorch.ops.aten.relu(x)",
        "from torch import nn\nnn.modules._functions.x",
        "import torch.nn.functional as F\nF._canonical_mask(m)",
        "from torch._dynamo import config",
        "from torch import _C",
        "import torch._inductor.config",
        "from optuna.storages._rdb import models",
        "study._storage.set_trial_state_values(t._trial_id, state)",
    ],
)
def test_the_check_finds_private_use(source):
    assert private_uses(source), source


def test_the_check_leaves_public_use_alone():
    source = """
import torch as th
from torch import nn
import optuna
th.addmm(b, x, w.t()).relu_()
g.masked_fill(a <= 0, 0.0)
th.optim.Adam(ps, fused=True).step()
nn.functional.mse_loss(x, y)
print(th.__version__, optuna.storages.fail_stale_trials)
self._storage = storage
model._predict(obs)
"""
    assert private_uses(source) == []


def test_library_uses_no_private_torch_or_optuna_api():
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) > 20 and PACKAGE / "common" / "log_likelihood.py" in files
    found = [f"{path.relative_to(PACKAGE.parent)}:{use}" for path in files for use in private_uses(path.read_text())]
    assert found == []
