"""The tuning modules import each other without cycles: study (the workers) and export (the files) stay apart.

Read from the source with ``ast``, so an import placed inside a function (a "lazy" import, which hides a cycle from
the import system until that function runs) counts the same as one at the top of the module.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

TUNING = Path(__file__).resolve().parents[1] / "sb3_hier" / "tuning"
PACKAGE = "sb3_hier.tuning"


def imported_modules(path: Path) -> set[str]:
    """Every module ``path`` imports anywhere (module level, functions, ``importlib.import_module("...")`` calls).

    ``from pkg import name`` yields both ``pkg`` and ``pkg.name`` (``name`` may be a submodule).
    """
    module = f"{PACKAGE}.{path.stem}" if path.stem != "__init__" else PACKAGE
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against this module's package
                package = module.split(".") if path.stem == "__init__" else module.split(".")[:-1]
                parts = package[: len(package) - (node.level - 1)]
                base = ".".join(parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names)
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, (ast.Attribute, ast.Name))
            and (node.func.attr if isinstance(node.func, ast.Attribute) else node.func.id) == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            found.add(node.args[0].value)
    return found


def tuning_graph() -> dict[str, set[str]]:
    """Submodule of sb3_hier.tuning -> the sb3_hier.tuning submodules it imports (the package itself left out)."""
    modules = {p.stem: p for p in TUNING.glob("*.py") if p.stem != "__init__"}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        graph[name] = {m.split(".")[2] for m in imported_modules(path) if m.startswith(PACKAGE + ".")} & set(modules)
        graph[name].discard(name)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


@pytest.mark.parametrize(("module", "other"), [("study", "export"), ("export", "study")])
def test_study_and_export_do_not_import_each_other(module: str, other: str) -> None:
    imports = imported_modules(TUNING / f"{module}.py")
    assert f"{PACKAGE}.{other}" not in imports, f"sb3_hier/tuning/{module}.py imports sb3_hier.tuning.{other}"


def test_the_tuning_modules_import_each_other_without_cycles() -> None:
    graph = tuning_graph()
    assert {"study", "export", "summary"} <= set(graph)
    assert find_cycle(graph) is None, f"import cycle in sb3_hier.tuning: {' -> '.join(find_cycle(graph) or [])}"


def test_the_checker_sees_imports_inside_functions(tmp_path: Path) -> None:
    # the shape of the cycle that was removed: export importing from study inside a function, study from export
    fake = tmp_path / "export.py"
    fake.write_text("def export_study():\n    from sb3_hier.tuning.study import trial_counts\n")
    assert "sb3_hier.tuning.study" in imported_modules(fake)
    fake.write_text("def f():\n    from . import study\n    import importlib\n    importlib.import_module('x.y')\n")
    assert {"sb3_hier.tuning.study", "x.y"} <= imported_modules(fake)
    assert find_cycle({"study": {"export"}, "export": {"summary"}, "summary": {"study"}}) == [
        "export",
        "summary",
        "study",
        "export",
    ]


def test_the_moved_helpers_are_still_reachable_from_study() -> None:
    pytest.importorskip("optuna")
    from sb3_hier.tuning import study, summary

    assert study.trial_counts is summary.trial_counts and study.export_study is summary.export_study
    assert study.counts is summary.counts and study.settings_dict is summary.settings_dict
