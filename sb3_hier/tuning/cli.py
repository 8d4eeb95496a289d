"""Command line of ``sb3-hier tune`` / ``python -m sb3_hier.tune`` (see docs/tuning.md)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from sb3_hier.common.extras import MissingExtraError, require
from sb3_hier.tuning.spaces import PRUNERS, SAMPLERS, SEARCH_SPACES

EPILOG = """storage: nothing = <out>/study.db (SQLite, one process); postgresql://user@host:port/db = many workers and
machines, a killed worker's trial is failed by the heartbeat and retried; path.log = journal file (several processes
on one machine). Watch a study with: optuna-dashboard <storage URL or journal file>."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``tune``."""
    p.add_argument("--algo", required=True, help=f"one of {', '.join(sorted(SEARCH_SPACES))}")
    p.add_argument("--env", required=True, help="registered env id, e.g. sb3_hier/PointMass-v0")
    p.add_argument("--trials", type=int, required=True, help="trials to finish in total (across workers and resumes)")
    p.add_argument("--timesteps", type=int, required=True, help="env steps per trial")
    p.add_argument("--storage", default=None, help="postgresql://..., sqlite:///f.db or a journal file path.log")
    p.add_argument("--study-name", default=None, help="default <algo>-<env>; an existing study is resumed")
    p.add_argument("--jobs", type=int, default=1, help="worker processes on this machine (SQLite: 1)")
    p.add_argument("--pruner", default="median", choices=PRUNERS)
    p.add_argument("--sampler", default="tpe", choices=SAMPLERS)
    p.add_argument("--out", default=None, help="output folder (default runs/tuning/<study-name>)")
    p.add_argument("--config", default=None, help="base rl-zoo3-format yml (default zoo_configs/<algo>.yml)")
    p.add_argument("--hparam", action="append", default=[], metavar="KEY=VALUE",
                   help="hold a hyperparameter fixed (not searched), repeatable")  # fmt: skip
    p.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="env kwarg, repeatable")
    p.add_argument("--n-evaluations", type=int, default=4, help="evaluations (pruning points) per trial")
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=0, help="training seed of every trial (sampler seeds derive from it)")
    p.add_argument("--startup-trials", type=int, default=5, help="random trials before TPE, unpruned trials")
    p.add_argument("--heartbeat-interval", type=int, default=60, help="seconds (PostgreSQL/RDB storages)")
    p.add_argument("--grace-period", type=int, default=None, help="seconds without heartbeat before a trial fails")
    p.add_argument("--no-keep-models", dest="keep_models", action="store_false", help="delete each trial's model.zip")
    p.add_argument("--compare-seeds", type=int, nargs="*", default=[],
                   help="afterwards retrain the defaults and the best params on these seeds (comparison.md)")  # fmt: skip


def _kv(items: list[str], flag: str, algo: str | None = None) -> dict[str, Any]:
    from sb3_hier.experiments.config import parse_key_values, parse_overrides

    if algo is not None:
        return parse_overrides(items, algo)
    return parse_key_values(items, flag)


def cmd_tune(args: argparse.Namespace) -> int:
    """Handler of ``tune``."""
    with require("tune", feature="sb3-hier tune"):
        from sb3_hier.tuning.study import TuneSettings, tune

    study_name = args.study_name or f"{args.algo}-{args.env.replace('/', '-')}"
    settings = TuneSettings(
        algo=args.algo,
        env=args.env,
        n_trials=args.trials,
        timesteps=args.timesteps,
        out=args.out or f"runs/tuning/{study_name}",
        storage=args.storage,
        study_name=study_name,
        jobs=args.jobs,
        pruner=args.pruner,
        sampler=args.sampler,
        n_evaluations=args.n_evaluations,
        eval_episodes=args.eval_episodes,
        config=args.config,
        fixed=_kv(args.hparam, "--hparam", args.algo) if args.algo in SEARCH_SPACES else {},
        env_kwargs=_kv(args.env_kwarg, "--env-kwarg"),
        seed=args.seed,
        startup_trials=args.startup_trials,
        heartbeat_interval=args.heartbeat_interval,
        grace_period=args.grace_period,
        keep_models=args.keep_models,
    )
    res = tune(settings)
    print(json.dumps({"study": res.study_name, "storage": res.storage, "counts": res.counts, "wall_seconds": res.wall_seconds,
                      "best": res.best, "files": res.files}, indent=2))  # fmt: skip
    print(f"dashboard: optuna-dashboard {res.storage}")
    if res.interrupted:
        print(f"stopped before {settings.n_trials} trials were done; run the same command again to continue", file=sys.stderr)
        return 130
    if args.compare_seeds and "best_config" in res.files:
        from sb3_hier.tuning.compare import compare_with_defaults

        compare_with_defaults(settings, res.files["best_config"], args.compare_seeds)
        print((settings.out + "/comparison.md") + ":\n" + open(settings.out + "/comparison.md").read())
    return 0


def add_tune_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``tune`` to an ``argparse`` subparsers object (``sb3-hier``'s); its handler is ``args.func``."""
    p = sub.add_parser("tune", help="Optuna hyperparameter search (SQLite, PostgreSQL or journal storage)", epilog=EPILOG)
    add_arguments(p)
    p.set_defaults(func=cmd_tune)
    return p


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m sb3_hier.tune``."""
    p = argparse.ArgumentParser(prog="python -m sb3_hier.tune", description="Optuna hyperparameter search", epilog=EPILOG)
    add_arguments(p)
    return p


def main(argv: list[str] | None = None) -> int:
    """``python -m sb3_hier.tune ...``; user errors exit with status 2 and a one-line message."""
    from sb3_hier.experiments.config import ConfigError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return cmd_tune(args)
    except (ConfigError, ValueError, FileNotFoundError, MissingExtraError) as e:
        parser.exit(2, f"sb3-hier tune: error: {e}\n")
    return 0  # pragma: no cover
