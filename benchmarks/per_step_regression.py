"""CPU time per env step of this checkout's HierarchicalSAC against another checkout's, SB3 SAC measured beside them.

A no-regression check for changes to the algorithm (CPU time per step within a few % of a reference commit's):
each model is built in its own child process, started in the given source tree so that its ``sb3_hier`` is imported
from there (``git worktree add /tmp/base <commit>`` makes one), learns past its warm-up, and then times ``--repeats``
× ``--steps`` more steps with the CPU clock of that process. The rounds interleave the trees, so a change in the
machine's load hits every row alike; the medians over all repeats are printed with their ratios::

    git worktree add /tmp/sb3_hier_base 1f2405b
    OMP_NUM_THREADS=1 python benchmarks/per_step_regression.py --baseline-tree /tmp/sb3_hier_base \\
        --variant 'current-table1=current:{"manager_kwargs":{"gradient_steps":-1,"learning_rate":1e-4}}' \\
        --variant 'baseline-defaults=baseline:{}'

A variant is ``NAME=TREE:{json}`` with TREE ``current`` or ``baseline``; ``sac`` (SB3's SAC, same networks, from the
current tree's environment) is always measured too. The JSON goes to that tree's ``HierarchicalSAC`` as it is, so it
must be in that tree's constructor form: a tree from before ``manager_kwargs`` / ``worker_kwargs`` takes the flat
names (``{"manager_gradient_steps": -1, "manager_learning_rate": 1e-4}``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_CHILD = r"""
import json, sys
import torch as th
th.set_num_threads(1)
spec = json.loads(sys.argv[1])
import sb3_hier
assert sb3_hier.__file__.startswith(spec["tree"]), (sb3_hier.__file__, spec["tree"])
sys.path.insert(0, spec["benchmarks"])  # the timing loop of maze_cost.py, from this checkout, for every tree
from maze_cost import cpu_ms_per_step
from stable_baselines3 import SAC
from sb3_hier import HierarchicalSAC
common = {"learning_starts": spec["warmup"], "seed": 0, "policy_kwargs": {"net_arch": spec["net_arch"]}}
cls = SAC if spec["algo"] == "sac" else HierarchicalSAC
model = cls("MlpPolicy", spec["env"], **common, **spec["hparams"])
times = cpu_ms_per_step(model, spec["warmup"] + spec["settle"], spec["steps"], spec["repeats"])
print("RESULT " + json.dumps({"ms": times, "file": sb3_hier.__file__}))
"""


def parse_variant(text: str) -> tuple[str, str, dict]:
    """``NAME=TREE:{json}`` -> (name, tree, hyperparameters).

    :param text: the variant as given on the command line.
    """
    name, sep, rest = text.partition("=")
    tree, sep2, params = rest.partition(":")
    if not sep or not sep2 or tree not in ("current", "baseline"):
        raise argparse.ArgumentTypeError(f"--variant {text!r}: expected NAME=current:{{json}} or NAME=baseline:{{json}}")
    hparams = json.loads(params)
    if not isinstance(hparams, dict):
        raise argparse.ArgumentTypeError(f"--variant {text!r}: the hyperparameters must be a JSON object")
    return name, tree, hparams


def run_child(tree: Path, algo: str, hparams: dict, args: argparse.Namespace) -> tuple[list[float], str]:
    """Per-step CPU milliseconds of one model built from ``tree``'s ``sb3_hier``, and the ``sb3_hier`` file it imported."""
    spec = {
        "tree": str(tree),
        "benchmarks": str(ROOT / "benchmarks"),
        "algo": algo,
        "hparams": hparams,
        "env": args.env,
        "net_arch": list(args.net_arch),
        "warmup": args.warmup,
        "settle": args.settle,
        "steps": args.steps,
        "repeats": args.repeats,
    }
    env = {**os.environ, "PYTHONPATH": str(tree) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(spec)], capture_output=True, text=True, env=env, cwd=tree)
    lines = [line for line in proc.stdout.splitlines() if line.startswith("RESULT ")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"child for {tree} ({algo}) failed:\n{proc.stderr[-3000:]}")
    result = json.loads(lines[-1][len("RESULT ") :])
    return result["ms"], result["file"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline-tree", type=Path, required=True, help="source tree of the commit to compare with")
    parser.add_argument("--variant", type=parse_variant, action="append", required=True, help="NAME=TREE:{json}")
    parser.add_argument("--env", default="sb3_hier/PointMass-v0")
    parser.add_argument("--net-arch", type=int, nargs="+", default=[256, 256])
    parser.add_argument("--warmup", type=int, default=200, help="learning_starts")
    parser.add_argument("--settle", type=int, default=100, help="training steps before timing")
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=2, help="interleaved rounds over all rows")
    args = parser.parse_args()
    if not (args.baseline_tree / "sb3_hier" / "__init__.py").is_file():
        parser.error(f"--baseline-tree {args.baseline_tree}: no sb3_hier/__init__.py there")

    trees = {"current": ROOT, "baseline": args.baseline_tree.resolve()}
    rows: list[tuple[str, str, str, dict]] = [("sac", "current", "sac", {})]
    rows += [(name, tree, "hsac", hparams) for name, tree, hparams in args.variant]
    times: dict[str, list[float]] = {name: [] for name, *_ in rows}
    sources: dict[str, str] = {}
    for _ in range(args.rounds):
        for name, tree, algo, hparams in rows:
            ms, sources[name] = run_child(trees[tree], algo, hparams, args)
            times[name] += ms
    medians = {name: statistics.median(ms) for name, ms in times.items()}
    first = rows[1][0]
    per_step = {k: round(v, 2) for k, v in medians.items()}
    print(json.dumps({"env": args.env, "net_arch": args.net_arch, "ms_cpu_per_step": per_step, "sb3_hier_file": sources}))
    for name, ms in medians.items():
        ratios = f"{ms / medians['sac']:5.2f}x SB3 SAC   {ms / medians[first]:5.2f}x {first}"
        print(f"{name:28s} {ms:7.2f} ms CPU / env step   {ratios}")


if __name__ == "__main__":
    main()
