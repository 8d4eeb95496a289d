"""Command line of sb3_hier: ``sb3-hier <command>`` or ``python -m sb3_hier <command>``.

``quickstart`` is the main job on a small embedded default: train HierarchicalSAC briefly on Panda Reach
(or any registered env), evaluate it, save the zip, and print where everything went. The experiment verbs
``train``, ``evaluate``, ``robustness``, ``plot``, ``plot-subgoals``, ``sweep`` and ``package`` live in
:mod:`sb3_hier.experiments` (see docs/experiments.md).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

DEFAULT_ENV = "sb3_hier/PandaReach-v0"


def quickstart(args: argparse.Namespace) -> int:
    import torch as th

    from sb3_hier import HierarchicalDDPG, HierarchicalSAC
    from sb3_hier.common.evaluation import evaluate_success

    if args.threads:
        th.set_num_threads(args.threads)
    algo = {"hsac": HierarchicalSAC, "hddpg": HierarchicalDDPG}[args.algo]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"Training {algo.__name__} on {args.env} for {args.timesteps} steps (seed {args.seed}) ...", flush=True)
    model = algo("MlpPolicy", args.env, seed=args.seed, verbose=args.verbose, learning_starts=min(1000, args.timesteps // 4))
    start = time.perf_counter()
    model.learn(args.timesteps, progress_bar=args.progress_bar)
    train_s = time.perf_counter() - start
    model_path = out / "model.zip"
    model.save(model_path)
    result = evaluate_success(model, args.env, args.eval_episodes, seed=10_000 + args.seed)
    result.update(
        env=args.env,
        algo=args.algo,
        timesteps=args.timesteps,
        seed=args.seed,
        train_seconds=round(train_s, 1),
        steps_per_second=round(args.timesteps / train_s, 1),
    )
    (out / "results.json").write_text(json.dumps(result, indent=2))
    print(json.dumps(result, indent=2))
    print(f"Model saved to {model_path}; load it with {algo.__name__}.load({str(model_path)!r})")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sb3-hier", description="Hierarchical SAC for Stable-Baselines3 and robosuite")
    sub = parser.add_subparsers(dest="command", required=True)
    q = sub.add_parser("quickstart", help="train briefly on a small default task, evaluate, save")
    q.add_argument("--env", default=DEFAULT_ENV, help=f"registered env id (default {DEFAULT_ENV})")
    q.add_argument("--algo", default="hsac", choices=["hsac", "hddpg"])
    q.add_argument("--timesteps", type=int, default=3000)
    q.add_argument("--seed", type=int, default=0)
    q.add_argument("--eval-episodes", type=int, default=5)
    q.add_argument("--out", default="runs/quickstart")
    q.add_argument("--threads", type=int, default=0, help="torch threads (0: torch's default)")
    q.add_argument("--verbose", type=int, default=0)
    q.add_argument("--progress-bar", action="store_true")
    q.set_defaults(func=quickstart)

    from sb3_hier.experiments.cli import add_commands

    add_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    from sb3_hier.common.extras import MissingExtraError
    from sb3_hier.experiments.cli import USER_ERRORS

    # a missing extra is a one-line message for every command; other user errors only for the experiment verbs
    errors = (MissingExtraError,) if args.command == "quickstart" else USER_ERRORS
    try:
        return int(args.func(args))
    except errors as e:
        parser.exit(2, f"sb3-hier {args.command}: error: {e}\n")


if __name__ == "__main__":
    sys.exit(main())
