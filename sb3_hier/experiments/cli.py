"""Argument parsers of the experiment verbs (``train``, ``evaluate``, ``robustness``, ``plot``, ``plot-subgoals``,
``sweep``, ``demos``, ``package``), added to ``sb3-hier``'s parser by :func:`add_commands`. Each handler calls the
module's Python function.
"""

from __future__ import annotations

import argparse
import functools
import json
import shlex
import sys
from collections.abc import Callable
from typing import Any

from sb3_hier.common.extras import MissingExtraError, require
from sb3_hier.experiments.config import ALGOS, ConfigError, parse_key_values

Handler = Callable[[argparse.Namespace], int]


def _kv(items: list[str] | None, flag: str) -> dict[str, Any]:
    return parse_key_values(items, flag)


def _threads(args: argparse.Namespace) -> None:
    import torch as th

    if getattr(args, "threads", 0):
        th.set_num_threads(args.threads)


def _add_train_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--timesteps", type=int, default=None, help="env steps (default: the config's n_timesteps)")
    p.add_argument("--n-envs", type=int, default=None, help="parallel training envs (default: the config's n_envs)")
    p.add_argument("--hparam", action="append", default=[], metavar="KEY=VALUE",
                   help="hyperparameter override (Python literal), repeatable, e.g. --hparam learning_rate=1e-4")  # fmt: skip
    p.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="env kwarg, repeatable")
    p.add_argument("--eval-freq", type=int, default=10_000, help="env steps between evaluations (<=0: final only)")
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--eval-seed", type=int, default=10_000)
    p.add_argument("--checkpoint", action=argparse.BooleanOptionalAction, default=True,
                   help="write checkpoint/ (model + replay buffers) at each evaluation")  # fmt: skip
    p.add_argument("--resume", action=argparse.BooleanOptionalAction, default=True,
                   help="continue from OUT/checkpoint; skip a finished run")  # fmt: skip
    p.add_argument("--progress-bar", action=argparse.BooleanOptionalAction, default=True)
    p.add_argument("--verbose", type=int, default=0)
    p.add_argument("--threads", type=int, default=1, help="torch threads (0: torch's default)")
    p.add_argument(
        "--vec-env",
        default="dummy",
        choices=["dummy", "subproc"],
        help="subproc: each training env in its own process, one env too (overlap_updates_with_env needs it)",
    )
    p.add_argument("--device", default="auto")


def _requires(*extras: str) -> Callable[[Handler], Handler]:
    """Run a ``cmd_<verb>`` handler inside :func:`~sb3_hier.common.extras.require`, so that a missing optional module
    fails with one message naming every extra the verb needs (``pip install "sb3-hier[zoo,plots]"`` for ``plot``).

    :param extras: the extras of the verb.
    """

    def decorate(handler: Handler) -> Handler:
        feature = "sb3-hier " + handler.__name__.removeprefix("cmd_")

        @functools.wraps(handler)
        def run(args: argparse.Namespace) -> int:
            with require(*extras, feature=feature):
                return handler(args)

        return run

    return decorate


@_requires("zoo")
def cmd_train(args: argparse.Namespace) -> int:
    from sb3_hier.experiments.train import train

    res = train(
        args.algo,
        args.env,
        args.out,
        timesteps=args.timesteps,
        seed=args.seed,
        n_envs=args.n_envs,
        config=args.config,
        hparams=args.hparam,
        env_kwargs=_kv(args.env_kwarg, "--env-kwarg"),
        eval_freq=args.eval_freq,
        eval_episodes=args.eval_episodes,
        eval_seed=args.eval_seed,
        checkpoint=args.checkpoint,
        resume=args.resume,
        progress_bar=args.progress_bar,
        verbose=args.verbose,
        threads=args.threads or None,
        vec_env=args.vec_env,
        device=args.device,
        command=shlex.join(["sb3-hier", *getattr(args, "argv", sys.argv[1:])]),
    )
    if res.skipped:
        print(f"{args.out}: already finished ({args.timesteps or 'config'} steps); nothing to do (--no-resume retrains)")
    print(json.dumps({"out": str(res.out), "final_eval": res.final}, indent=2))
    return 0


@_requires("zoo")
def cmd_evaluate(args: argparse.Namespace) -> int:
    from sb3_hier.experiments.evaluate import RESULT_COLUMNS, action_flags, evaluate, format_rows, write_rows

    _threads(args)
    mode = _evaluation_mode(args)
    if args.manager_ablation:
        return _evaluate_manager_ablation(args, mode)
    deterministic, manager_deterministic = action_flags(mode)
    try:
        rows = evaluate(
            args.path,
            env=args.env,
            algo=args.algo,
            episodes=10 if args.episodes is None else args.episodes,
            forces=args.force,
            noise=args.noise,
            friction=args.friction,
            deterministic=deterministic,
            seed=args.seed,
            env_kwargs=_kv(args.env_kwarg, "--env-kwarg"),
            manager_deterministic=manager_deterministic,
        )
    except TypeError as err:
        if manager_deterministic is None:
            raise
        raise ConfigError(f"--mode {mode}: {err}; a flat policy is its own worker: use --mode stochastic") from None
    print(format_rows(rows))
    if args.out:
        print(f"written {write_rows(rows, args.out, RESULT_COLUMNS)}")
    return 0


def _evaluation_mode(args: argparse.Namespace) -> str:
    """The action mode of ``evaluate``: ``--mode``, or ``--stochastic`` (short for ``--mode stochastic``)."""
    if args.stochastic and args.mode not in (None, "stochastic"):
        raise ConfigError(f"--stochastic is short for --mode stochastic: drop it or --mode {args.mode}")
    return "stochastic" if args.stochastic else args.mode or "deterministic"


# ---- `evaluate --manager-ablation` (sb3_hier.common.ablation) --------------------------------------------------------
def _evaluate_manager_ablation(args: argparse.Namespace, mode: str) -> int:
    """``sb3-hier evaluate RUN --manager-ablation``: the table of modes, the verdict, and the CSV with ``--out``."""
    from sb3_hier.common.ablation import format_ablation, hierarchy_verdict
    from sb3_hier.experiments.evaluate import ABLATION_COLUMNS, ablation_out_path, evaluate_manager_ablation, write_rows

    perturbations = {"--force": args.force != [0.0], "--noise": args.noise != 0.0, "--friction": args.friction is not None}
    given = [flag for flag, on in perturbations.items() if on]
    if given:
        raise ConfigError(f"--manager-ablation evaluates the unperturbed env: drop {', '.join(given)}")
    if mode == "stochastic-worker":
        raise ConfigError(
            "--manager-ablation --mode stochastic-worker: the ablation replaces the manager's sub-goals, "
            "so it runs deterministic or stochastic (both levels sample); drop --mode or pick one of those"
        )
    rows = evaluate_manager_ablation(
        args.path,
        env=args.env,
        algo=args.algo,
        episodes=50 if args.episodes is None else args.episodes,
        deterministic=mode == "deterministic",
        seed=args.seed,
        env_kwargs=_kv(args.env_kwarg, "--env-kwarg"),
    )
    print(format_ablation(rows))
    print(hierarchy_verdict(rows).message)
    if args.out:
        print(f"written {write_rows(rows, ablation_out_path(args.out), ABLATION_COLUMNS)}")
    return 0


# ---- end of `evaluate --manager-ablation` ----------------------------------------------------------------------------


@_requires("zoo")
def cmd_robustness(args: argparse.Namespace) -> int:
    from sb3_hier.experiments.robustness import robustness

    _threads(args)
    if args.stochastic and args.modes is not None:
        raise ValueError(f"--stochastic is short for --modes stochastic: drop it or --modes {' '.join(args.modes)}")
    res = robustness(args.runs, args.out, args.force, args.episodes, args.seed, not args.stochastic,
                     _kv(args.env_kwarg, "--env-kwarg"), verbose=True, noises=args.noise, frictions=args.friction,
                     expert=args.expert, push_bodies=args.push_body, modes=args.modes, managers=args.manager,
                     push_directions=args.push_directions,
                     until_below=args.until_below, force_step=args.force_step, max_force=args.max_force,
                     noise_step=args.noise_step, max_noise=args.max_noise)  # fmt: skip
    print(res["markdown"])
    print("written " + ", ".join(map(str, res["files"])))
    return 0


@_requires("zoo", "plots")
def cmd_plot(args: argparse.Namespace) -> int:
    from sb3_hier.experiments.plot import plot

    files = plot(args.runs, args.out, args.robustness, args.title, args.threshold)
    print("written " + ", ".join(map(str, files)))
    return 0


@_requires("zoo", "plots")
def cmd_plot_subgoals(args: argparse.Namespace) -> int:
    from sb3_hier.experiments.subgoals import plot_subgoals

    _threads(args)
    res = plot_subgoals(
        args.path,
        out=args.out,
        env=args.env,
        algo=args.algo,
        episodes=args.episodes,
        seed=args.seed,
        mode=args.mode,
        env_kwargs=_kv(args.env_kwarg, "--env-kwarg"),
        drift=args.drift,
        title=args.title,
        view=args.view,
    )
    for row in res["summary"]:
        print(json.dumps(row))
    print(f"written {res['png']}")
    return 0


@_requires("zoo")
def cmd_sweep(args: argparse.Namespace) -> int:
    from sb3_hier.experiments.sweep import sweep

    extra = {"eval_freq": args.eval_freq, "eval_episodes": args.eval_episodes}
    if args.n_envs is not None:
        extra["n_envs"] = args.n_envs
    rows = sweep(args.algos, args.envs, args.seeds, args.out, args.timesteps, args.jobs, args.config_dir, args.hparam,
                 args.env_kwarg, extra, storage=args.storage, study_name=args.study_name,
                 heartbeat_interval=args.heartbeat_interval, grace_period=args.grace_period)  # fmt: skip
    failed = [r for r in rows if r["status"].startswith("failed")]
    print(f"{len(rows)} runs: {sum(r['status'] == 'skipped' for r in rows)} skipped, "
          f"{sum(r['status'] == 'finished' for r in rows)} trained, {len(failed)} failed")  # fmt: skip
    for r in failed:
        print(f"  {r['algo']} {r['env']} seed {r['seed']}: {r['status']}")
    return 1 if failed else 0


@_requires("zoo")
def cmd_package(args: argparse.Namespace) -> int:
    from sb3_hier.experiments.package import package

    _threads(args)
    res = package(args.run_dir, args.out, args.force, args.episodes, args.seed, args.video, args.repo_id)
    print(json.dumps(res["results"]["per_force"], indent=2))
    print(f"written {args.out}: " + ", ".join(p.name for p in res["files"]))
    print(f"upload (needs network and `hf auth login`): hf upload {args.repo_id or '<user>/<repo>'} {args.out} .")
    return 0


def cmd_demos(args: argparse.Namespace) -> int:
    from sb3_hier.experiments import demos

    env_kwargs: dict[str, Any] = {}
    if args.env is None:
        if args.action == "collect":
            raise ValueError("sb3-hier demos collect: --env ENV is required (a Panda task, e.g. sb3_hier/PandaLift-v0)")
        # info reads the file against the env it was recorded in, unless --env names another
        from sb3_hier.common.demonstrations import recorded_env

        args.env, env_kwargs = recorded_env(args.file)
        if not args.env:
            raise ValueError(f"sb3-hier demos info {args.file}: the file names no gymnasium env id; pass --env ENV")
    if args.algo is not None:  # the env settings the model will learn with: those of its config entry
        from sb3_hier.experiments import config as cfg

        _, run = cfg.resolve(args.algo, cfg.load_config(args.algo, args.env, args.config))
        env_kwargs.update(run["env_kwargs"])
    env_kwargs.update(_kv(args.env_kwarg, "--env-kwarg"))
    if args.action == "collect":
        if args.episodes is None:
            raise ValueError("sb3-hier demos collect: --episodes N is required")
        summary = demos.record(
            args.env, args.file, args.episodes, env_kwargs, args.action_noise, args.seed, args.successful_only
        )
    else:
        summary = demos.describe(args.file, args.env, env_kwargs)
    print(json.dumps(summary, indent=2))
    return 0


def add_commands(sub: Any) -> None:
    """Add the experiment verbs to an ``argparse`` subparsers object."""
    algos = sorted(ALGOS)
    t = sub.add_parser("train", help="train one algorithm on one env and seed into a run folder")
    t.add_argument("--algo", required=True, help=f"one of {', '.join(algos)}")
    t.add_argument("--env", required=True, help="registered env id, e.g. sb3_hier/PandaReach-v0")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--config", default=None, help="rl-zoo3-format yml (default zoo_configs/<algo>.yml)")
    t.add_argument("--out", required=True, help="run folder")
    _add_train_options(t)
    t.set_defaults(func=cmd_train)

    e = sub.add_parser("evaluate", help="success rate and return of a checkpoint, optionally under perturbation")
    e.add_argument("path", help="run folder or model zip")
    e.add_argument("--algo", default=None, help=f"needed for a zip outside a run folder: {', '.join(algos)}")
    e.add_argument("--env", default=None, help="env id (default: the run's)")
    e.add_argument("--episodes", type=int, default=None, help="episodes (default 10; 50 per mode with --manager-ablation)")
    e.add_argument("--force", type=float, nargs="+", default=[0.0], help="force magnitudes in N, e.g. 0 5 10 15")
    e.add_argument("--noise", type=float, default=0.0, help="sensor-noise std on every observation entry")
    e.add_argument("--friction", type=float, nargs=2, default=None, metavar=("LOW", "HIGH"), help="friction scale range")
    e.add_argument("--mode", default=None, choices=["deterministic", "stochastic", "stochastic-worker"],
                   help="deterministic (default), stochastic (both levels sample) or stochastic-worker (hsac: the "
                   "worker samples under the manager's deterministic sub-goals)")  # fmt: skip
    e.add_argument("--stochastic", action="store_true", help="short for --mode stochastic")
    e.add_argument("--seed", type=int, default=10_000, help="seed of the first episode")
    e.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE")
    e.add_argument("--out", default=None, help="write the rows (.csv or .json); with --manager-ablation a folder "
                   "gets OUT/manager_ablation.csv")  # fmt: skip
    e.add_argument("--manager-ablation", action="store_true",
                   help="hsac/hddpg only: the same worker with the manager's, zero, random and frozen sub-goals, the "
                   "sub-goal attainment of each, and whether the hierarchy is used")  # fmt: skip
    e.add_argument("--threads", type=int, default=1)
    e.set_defaults(func=cmd_evaluate)

    r = sub.add_parser("robustness", help="Table 2: success %% per algorithm and perturbation, mean and 95%% CI over seeds",
                       description="Table 2: every run in every column (force levels on each push body, then "
                       "sensor-noise stds and friction ranges at 0 N) on the same seeded episodes; mean and 95% CI over "
                       "seeds. Per-run results are cached in each run's robustness.json. Sweeps (--force-step/--max-force, "
                       "--noise-step/--max-noise, --until-below) add magnitudes to the breaking point; the half-success "
                       "magnitudes go to robustness_summary.csv, the curves to robustness_<dimension>.png.")  # fmt: skip
    r.add_argument("runs", nargs="+", help="run folders or sweep roots")
    r.add_argument("--out", required=True, help="folder for robustness.csv / robustness.md / robustness_runs.csv")
    r.add_argument("--force", type=float, nargs="+", default=None, metavar="N",
                   help="ForceDisturbance magnitudes (N), a column each (default 0 5 10 15; 0 with --force-step)")  # fmt: skip
    r.add_argument("--noise", type=float, nargs="+", default=[], metavar="STD",
                   help="SensorNoise stds on every observation entry, one column each at 0 N, e.g. 0.01 0.05")  # fmt: skip
    r.add_argument("--friction", nargs="+", default=[], metavar="LOW-HIGH",
                   help="FrictionRandomization scale ranges, 0 < LOW <= HIGH, a column each at 0 N, e.g. 0.5-1.5")  # fmt: skip
    r.add_argument("--push-body", nargs="+", default=["hand"], metavar="BODY",
                   help="what the forces push: hand (default), object (Lift/PickPlace: the cube, Stack: cube A) or a "
                   "MuJoCo body name; several give a force column (and sweep) each")  # fmt: skip
    r.add_argument("--push-directions", nargs="+", default=["any"], metavar="SET",
                   help="the pushes' directions: any (default, uniform on the sphere) and/or horizontal (in the world's "
                   "x-y plane: slides the object instead of lifting it); each gives a force column (and sweep) per "
                   "body")  # fmt: skip
    r.add_argument("--modes", nargs="+", default=None, metavar="MODE",
                   help="action modes, deterministic, stochastic (both levels sample) and/or stochastic-worker (hsac: "
                   "the worker samples under the manager's deterministic sub-goals; flat runs: stochastic) (default: "
                   "deterministic); ddpg runs are evaluated deterministically, their policy does not sample")  # fmt: skip
    r.add_argument("--manager", nargs="+", default=["replan"], metavar="SETTING",
                   help="hsac/hddpg: replan (default, the manager decides every manager period) and/or frozen (the "
                   "episode's first sub-goal is kept); flat runs are evaluated as replan")  # fmt: skip
    r.add_argument("--until-below", type=float, default=None, metavar="FRACTION",
                   help="stop each sweep at the first magnitude where the best algorithm's mean success (expert "
                   "excluded) is below FRACTION, in (0, 1)")  # fmt: skip
    r.add_argument("--force-step", type=float, default=None, metavar="N", help="force sweep: 0, N, 2 N, …, --max-force")
    r.add_argument("--max-force", type=float, default=None, metavar="N", help="the force sweep's largest magnitude (N)")
    r.add_argument("--noise-step", type=float, default=None, metavar="STD", help="noise sweep: 0, STD, 2 STD, …, --max-noise")
    r.add_argument("--max-noise", type=float, default=None, metavar="STD", help="the noise sweep's largest std")
    r.add_argument("--expert", action="store_true",
                   help="add a row for the scripted expert (ScriptedExpert) on the env and env kwargs of each env's "
                   "first run, same episodes, every column; skipped with a note for non-Panda envs")  # fmt: skip
    r.add_argument("--episodes", type=int, default=10, help="episodes per run and column")
    r.add_argument("--seed", type=int, default=10_000, help="seed of the first episode (episode k: SEED + k)")
    r.add_argument("--stochastic", action="store_true", help="short for --modes stochastic")
    r.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE")
    r.add_argument("--threads", type=int, default=1)
    r.set_defaults(func=cmd_robustness)

    p = sub.add_parser("plot", help="learning curves (mean ± 95%% CI over seeds) and the robustness chart, PNG")
    p.add_argument("runs", nargs="*", help="run folders or sweep roots")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--robustness", default=None,
                   help="robustness.csv to chart: success vs magnitude, a panel per env and perturbation kind")  # fmt: skip
    p.add_argument("--title", default=None)
    p.add_argument("--threshold", type=float, default=0.9,
                   help="success rate steps_to_success.csv counts env steps and wall time to (default 0.9)")  # fmt: skip
    p.set_defaults(func=cmd_plot)

    g = sub.add_parser("plot-subgoals", help="one seeded evaluation episode with the manager's sub-goals, PNG")
    g.add_argument("path", help="run folder or model zip (hsac or hddpg)")
    g.add_argument("--algo", default=None, choices=["hddpg", "hsac"], help="needed for a zip outside a run folder")
    g.add_argument("--env", default=None, help="env id (default: the run's)")
    g.add_argument("--episodes", type=int, default=1, help="episodes (seeds SEED, SEED+1, ...), one panel each")
    g.add_argument("--seed", type=int, default=10_000, help="seed of the first episode (evaluate's default)")
    g.add_argument("--mode", default="deterministic", choices=["deterministic", "stochastic-manager", "stochastic"],
                   help="deterministic: both levels; stochastic-manager: sampled sub-goals, deterministic worker; "
                   "stochastic: both sample")  # fmt: skip
    g.add_argument("--drift", action="store_true", help="also draw the target held at every step")
    g.add_argument("--view", default="auto", choices=["auto", "plane", "timeline"],
                   help="plane: the first two goal dims as a map; timeline: every goal dim against time over the task's "
                   "phases (approach, grasp, lift, ...); auto: timeline on Panda envs, plane otherwise")  # fmt: skip
    g.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE")
    g.add_argument("--title", default=None, help="first title line (default: env id, mode, c)")
    g.add_argument("--out", default=None, help="PNG file (default: subgoals.png in the run folder / next to the zip)")
    g.add_argument("--threads", type=int, default=1)
    g.set_defaults(func=cmd_plot_subgoals)

    s = sub.add_parser("sweep", help="algorithms × seeds × envs: sequential, --jobs N, or workers sharing --storage")
    s.add_argument("--algos", nargs="+", required=True, help=f"of {', '.join(algos)}")
    s.add_argument("--envs", nargs="+", required=True)
    s.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    s.add_argument("--out", "--root", dest="out", required=True, help="sweep root: OUT/<algo>/<env>_<seed>/")
    s.add_argument("--timesteps", type=int, default=None)
    s.add_argument("--jobs", type=int, default=1, help="parallel training processes (not with --storage)")
    s.add_argument("--storage", default=None,
                   help="postgresql://user@host:port/db or a journal file path.log: this process is one worker of a sweep "
                   "shared by every worker (any machine) started with the same command, storage and shared --out")  # fmt: skip
    s.add_argument("--study-name", default=None, help="the sweep's study on --storage (default sweep-<OUT's folder name>)")
    s.add_argument("--heartbeat-interval", type=int, default=60, help="seconds (PostgreSQL storages)")
    s.add_argument("--grace-period", type=int, default=None, help="seconds without heartbeat before a run is claimed again")
    s.add_argument("--config-dir", default=None, help="folder with <algo>.yml (default zoo_configs/)")
    s.add_argument("--hparam", action="append", default=[], metavar="[ALGO:]KEY=VALUE")
    s.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE")
    s.add_argument("--eval-freq", type=int, default=10_000)
    s.add_argument("--eval-episodes", type=int, default=10)
    s.add_argument("--n-envs", type=int, default=None)
    s.set_defaults(func=cmd_sweep)

    d = sub.add_parser("demos", help="record the scripted expert into a demonstration file (robomimic hdf5), or describe one")
    d.add_argument("action", choices=["collect", "info"], help="collect: run the expert and write FILE; info: summarise FILE")
    d.add_argument("file", help="the hdf5 file")
    d.add_argument("--env", default=None, help="env id, e.g. sb3_hier/PandaStack-v0 (collect: a Panda task, required; "
                   "info: default the env and env kwargs the file was recorded with)")  # fmt: skip
    d.add_argument("--episodes", type=int, default=None, help="collect: episodes to record")
    d.add_argument("--action-noise", type=float, default=0.0, help="collect: Gaussian noise std, fraction of the action range")
    d.add_argument("--seed", type=int, default=20_000, help="collect: reset seed of the first episode")
    d.add_argument("--successful-only", action="store_true", help="collect: write only the episodes that succeed")
    d.add_argument("--algo", default=None, help="take the env kwargs of this algorithm's config entry for --env")
    d.add_argument("--config", default=None, help="with --algo: the config file (default zoo_configs/<algo>.yml)")
    d.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="env kwarg, repeatable")
    d.set_defaults(func=cmd_demos)

    k = sub.add_parser("package", help="a run folder as an offline Hugging Face Hub model folder")
    k.add_argument("run_dir")
    k.add_argument("--out", required=True)
    k.add_argument("--force", type=float, nargs="+", default=None, help="force levels (default 0 5 10 15 on Panda)")
    k.add_argument("--episodes", type=int, default=10)
    k.add_argument("--seed", type=int, default=10_000)
    k.add_argument("--video", action="store_true", help="also render replay.mp4 (needs an offscreen renderer)")
    k.add_argument("--repo-id", default=None, help="Hub repo named in the card, e.g. user/hsac-PandaReach")
    k.add_argument("--threads", type=int, default=1)
    k.set_defaults(func=cmd_package)

    from sb3_hier.tuning.cli import add_tune_parser  # `sb3-hier tune`, see docs/tuning.md

    add_tune_parser(sub)


#: the verbs whose errors are user errors (printed as one line, exit code 2)
USER_ERRORS = (ConfigError, FileNotFoundError, ValueError, MissingExtraError)
