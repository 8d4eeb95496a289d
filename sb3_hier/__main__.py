"""Command line of sb3_hier: ``sb3-hier <command>`` or ``python -m sb3_hier <command>``.

``quickstart`` is the main job on a small embedded default: train HierarchicalSAC on HIRO's deceptive U-maze
(or any registered env, e.g. ``sb3_hier/PandaReach-v0``) with the settings of ``zoo_configs/``, evaluating the
deterministic and the stochastic policy as it learns; then print the learning curve as a table, write it as
``learning_curve.png`` and save the model. It is ``sb3-hier train`` with a short budget, so its run folder is like
any other (resumable, read by ``sb3-hier evaluate / robustness / plot``). The experiment verbs ``train``,
``evaluate``, ``robustness``, ``plot``, ``plot-subgoals``, ``sweep`` and ``package`` live in
:mod:`sb3_hier.experiments` (see docs/experiments.md).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

#: HIRO's deceptive U-maze: flat SAC parks at the wall there, the hierarchy goes round
DEFAULT_ENV = "sb3_hier/PointUMaze-v0"
#: the quickstart's budget: HierarchicalSAC passes 90 % deterministic success on the U-maze within it
QUICKSTART_TIMESTEPS = 15_000


def quickstart(args: argparse.Namespace) -> int:
    from sb3_hier.experiments.plot import learning_curves, plot_learning_curves
    from sb3_hier.experiments.train import train

    out = Path(args.out)
    print(
        f"Training {args.algo} on {args.env} for {args.timesteps} steps (seed {args.seed}, settings: "
        f"{args.config or f'zoo_configs/{args.algo}.yml'}), evaluating every {args.eval_freq} steps on "
        f"{args.eval_episodes} fixed episodes; run folder {out}/",
        flush=True,
    )
    result = train(
        args.algo,
        args.env,
        out,
        timesteps=args.timesteps,
        seed=args.seed,
        config=args.config,
        eval_freq=args.eval_freq,
        eval_episodes=args.eval_episodes,
        progress_bar=not args.no_progress_bar,
        verbose=args.verbose,
        threads=args.threads,
    )
    if result.skipped:
        print(f"{out} already holds this finished run (delete the folder or pass --out to train again).")
    curve = plot_learning_curves(
        learning_curves([out]), out / "learning_curve.png", f"sb3-hier quickstart: {args.algo} on {args.env}"
    )
    rows = result.evaluations
    print(f"\n{'env steps':>10} {'success (deterministic)':>24} {'success (stochastic)':>21} {'return':>8}")
    for r in rows:
        stochastic = r.get("success_rate_stochastic", float("nan"))
        print(f"{int(r['timesteps']):>10} {r['success_rate']:>24.0%} {stochastic:>21.0%} {r['mean_return']:>8.1f}")
    final = rows[-1]
    summary = {
        "env": args.env,
        "algo": args.algo,
        "timesteps": int(final["timesteps"]),
        "seed": args.seed,
        "success_rate": final["success_rate"],
        "success_rate_stochastic": final.get("success_rate_stochastic"),
        "eval_episodes": args.eval_episodes,
        "train_seconds": final["wall_seconds"],
    }
    (out / "results.json").write_text(json.dumps(summary, indent=2))
    print(
        f"\nDeterministic success after {summary['timesteps']} steps: {final['success_rate']:.0%} of "
        f"{args.eval_episodes} episodes ({final['wall_seconds']:.0f} s of training and evaluation)."
    )
    print(f"Learning curve: {curve}; model: {out / 'model.zip'} (HierarchicalSAC.load, or sb3-hier evaluate {out}).")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sb3-hier", description="Hierarchical SAC for Stable-Baselines3 and robosuite")
    sub = parser.add_subparsers(dest="command", required=True)
    q = sub.add_parser("quickstart", help="train on a small default task (a deceptive U-maze), show the learning curve, save")
    q.add_argument("--env", default=DEFAULT_ENV, help=f"registered env id (default {DEFAULT_ENV})")
    q.add_argument("--algo", default="hsac", choices=["hsac", "hddpg", "sac", "ddpg"])
    q.add_argument("--timesteps", type=int, default=QUICKSTART_TIMESTEPS)
    q.add_argument("--seed", type=int, default=0)
    q.add_argument("--config", default=None, help="rl-zoo3-format yml (default zoo_configs/<algo>.yml)")
    q.add_argument("--eval-freq", type=int, default=2_500, help="env steps between evaluations")
    q.add_argument("--eval-episodes", type=int, default=10)
    q.add_argument("--out", default="runs/quickstart")
    q.add_argument("--threads", type=int, default=1, help="torch threads (0: torch's default)")
    q.add_argument("--verbose", type=int, default=0)
    q.add_argument("--no-progress-bar", action="store_true")
    q.set_defaults(func=quickstart)

    from sb3_hier.experiments.cli import add_commands

    add_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    from sb3_hier.experiments.cli import USER_ERRORS

    # a user error (bad config, missing extra) is a one-line message, not a traceback
    errors = USER_ERRORS
    try:
        return int(args.func(args))
    except errors as e:
        parser.exit(2, f"sb3-hier {args.command}: error: {e}\n")


if __name__ == "__main__":
    sys.exit(main())
