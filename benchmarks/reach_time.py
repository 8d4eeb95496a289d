"""Wall-clock time to 90 % deterministic success on Panda Reach: HierarchicalSAC vs SB3 SAC vs sbx SAC, one run each.

Every algorithm trains with the Reach settings of ``zoo_configs/`` (the same hyperparameters and networks; sbx SAC
gets SB3 SAC's), one torch/JAX thread, one after the other in this process, so the machine, the env and the
evaluation episodes are the same for all. Training runs in chunks of ``--eval-freq`` env steps; after each chunk the
deterministic policy (and the stochastic one) is evaluated on ``--eval-episodes`` seeded episodes. The training clock
stops during evaluations, so ``train_s`` is time spent in ``learn()`` only. A run stops at ``--timesteps`` or once it
has reached ``--threshold`` success ``--patience`` evaluations in a row. Prints and writes (``--out``) per run: steps
and training seconds to the threshold, steps/s, and every evaluation.

An entry of ``--algos`` is an algorithm (its zoo settings as they are) or, as maze.py's variants, ``NAME=ALGO:JSON``:
the zoo settings of ALGO with the JSON's constructor kwargs on top, reported as NAME, e.g.
``'hsac-hiro=hsac:{"manager_kwargs": {"gradient_steps": -1}}'`` (HIRO's manager schedule). As with ``sb3-hier train
--hparam manager_kwargs.gradient_steps=-1``, a ``manager_kwargs`` / ``worker_kwargs`` dict sets those options of the
zoo entry's dict and keeps its others; any other key replaces the zoo value. With
``"overlap_updates_with_env": true`` the training env is a one-env ``SubprocVecEnv`` (the overlap needs the env in its
own process; start Python with ``GOMP_SPINCOUNT=20000`` then, see the README's speed section).

Run it on an idle machine (nothing else running)::

    OMP_NUM_THREADS=1 python benchmarks/reach_time.py --algos sac sbx hsac --seeds 0 --out results/reach_time
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np

ENV = "sb3_hier/PandaReach-v0"


def parse_algo(text: str) -> tuple[str, str, dict[str, Any]]:
    """``ALGO`` or ``NAME=ALGO:JSON`` -> (name, algo, constructor kwargs over the zoo settings)."""
    if "=" not in text:
        return text, text, {}
    from maze import parse_variant  # the same syntax as maze.py's --variants

    return parse_variant(text)


def zoo_settings(algo: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """The zoo Reach entry of ``algo`` with ``overrides`` on top, as ``sb3-hier train --hparam`` applies them: the
    options in a ``manager_kwargs`` / ``worker_kwargs`` dict go into the entry's dict of that name one by one."""
    from sb3_hier.experiments import config as cfg

    dotted: dict[str, Any] = {}
    for key, value in overrides.items():
        if key in cfg.LEVEL_OPTIONS and isinstance(value, dict):
            dotted |= {f"{key}.{option}": v for option, v in value.items()}
        else:
            dotted[key] = value
    cfg.check_keys(algo, dotted, source=f"--algos {algo} overrides")
    return cfg.merge_overrides(cfg.load_config(algo, ENV), dotted)


def make_model(algo: str, seed: int, overrides: dict[str, Any] | None = None) -> Any:
    """The model with ``zoo_configs/``' Reach settings of ``algo`` (SB3 SAC's for sbx), ``overrides`` on top."""
    import gymnasium as gym

    from sb3_hier.experiments import config as cfg

    zoo_algo = "sac" if algo == "sbx" else algo
    model_kwargs, run = cfg.resolve(zoo_algo, zoo_settings(zoo_algo, overrides or {}), action_dim=4)
    if model_kwargs.get("overlap_updates_with_env"):
        # the overlap runs the updates while the env computes in its own process: it needs a SubprocVecEnv
        from stable_baselines3.common.vec_env import SubprocVecEnv

        from sb3_hier.experiments.common import make_env  # pickled by reference: registers the ids in that process

        env = SubprocVecEnv([functools.partial(make_env, ENV, run["env_kwargs"])])
    else:
        env = gym.make(ENV, **run["env_kwargs"])
    if algo == "sbx":
        from sbx import SAC as SbxSAC

        return SbxSAC(run["policy"], env, seed=seed, **model_kwargs), run["env_kwargs"]
    return cfg.check_algo(algo)(run["policy"], env, seed=seed, **model_kwargs), run["env_kwargs"]


def ran_with(model: Any, key: str, given: Any) -> Any:
    """The value of constructor argument ``key`` that ``model`` runs with. For ``manager_kwargs`` / ``worker_kwargs``
    the given keys are read from the level's checked options (``model.manager_config`` / ``model.worker_config``),
    so a key the model ignored or replaced shows its real value; other arguments are the model's attribute."""
    config = getattr(model, key.removesuffix("_kwargs") + "_config", None) if key.endswith("_kwargs") else None
    if isinstance(given, dict) and config is not None:
        return {k: getattr(config, k, None) for k in given}
    return getattr(model, key, None)


def run_one(entry: str, seed: int, args: argparse.Namespace) -> dict[str, Any]:
    import gymnasium as gym

    from sb3_hier.common.evaluation import evaluate_success

    name, algo, overrides = parse_algo(entry)
    model, env_kwargs = make_model(algo, seed, overrides)
    eval_env = gym.make(ENV, **env_kwargs)
    train_s, rows, streak = 0.0, [], 0
    reached: dict[str, float] | None = None
    while model.num_timesteps < args.timesteps:
        start = time.perf_counter()
        model.learn(args.eval_freq, reset_num_timesteps=False)
        train_s += time.perf_counter() - start
        det = evaluate_success(model, eval_env, args.eval_episodes, 10_000, deterministic=True)
        sto = evaluate_success(model, eval_env, args.eval_episodes, 10_000, deterministic=False)
        row = {"timesteps": model.num_timesteps, "train_s": round(train_s, 1)}
        row |= {"det_success": det["success_rate"], "stoch_success": sto["success_rate"]}
        rows.append(row)
        print(json.dumps({"algo": name, "seed": seed, **row}), flush=True)
        streak = streak + 1 if row["det_success"] >= args.threshold else 0
        if reached is None and row["det_success"] >= args.threshold:
            reached = {"timesteps": row["timesteps"], "train_s": row["train_s"]}
        if streak >= args.patience:
            break
    train_env = type(model.get_env()).__name__
    model.get_env().close()  # a SubprocVecEnv's process must not outlive its run
    eval_env.close()
    return {
        "algo": name,
        "seed": seed,
        "train_env": train_env,
        # what the model ran with, read back from it: an override it did not take would show here
        "overrides": {k: ran_with(model, k, v) for k, v in overrides.items()},
        "steps_to_threshold": None if reached is None else reached["timesteps"],
        "train_s_to_threshold": None if reached is None else reached["train_s"],
        "steps_per_s": round(model.num_timesteps / train_s, 1),
        "evaluations": rows,
    }


def summarise(results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per algorithm, over its seeds: mean ± 95 % CI of steps and of training seconds to the threshold (runs that did
    not reach it are counted in ``not_reached``, left out of the means), and the median steps/s."""
    from sb3_hier.experiments.common import mean_ci

    rows = []
    for algo in dict.fromkeys(r["algo"] for r in results):
        runs = [r for r in results if r["algo"] == algo]
        reached = [r for r in runs if r["steps_to_threshold"] is not None]
        steps = mean_ci([r["steps_to_threshold"] for r in reached])
        secs = mean_ci([r["train_s_to_threshold"] for r in reached])
        rows.append({"algo": algo, "seeds": len(runs), "not_reached": len(runs) - len(reached),
                     "steps_to_threshold": [round(v, 1) for v in steps], "train_s_to_threshold": [round(v, 1) for v in secs],
                     "median_steps_per_s": float(np.median([r["steps_per_s"] for r in runs]))})  # fmt: skip
    return rows


def report(results: list[dict[str, Any]], summary: list[dict[str, Any]]) -> None:
    """Print one line per run, then (several seeds) one per algorithm."""
    print(f"\n{'algo':>6} {'seed':>4} {'steps to 90%':>13} {'train s to 90%':>15} {'steps/s':>8}")
    for r in results:
        steps = "not reached" if r["steps_to_threshold"] is None else str(r["steps_to_threshold"])
        secs = "-" if r["train_s_to_threshold"] is None else f"{r['train_s_to_threshold']:.0f}"
        print(f"{r['algo']:>6} {r['seed']:>4} {steps:>13} {secs:>15} {r['steps_per_s']:>8}")
    if any(row["seeds"] > 1 for row in summary):
        print(f"\n{'algo':>6} {'seeds':>5} {'steps to 90% (mean ± CI)':>25} {'train s to 90%':>15} {'median steps/s':>15}")
        for row in summary:
            (steps, dsteps), (secs, dsecs) = row["steps_to_threshold"], row["train_s_to_threshold"]
            missed = f" ({row['not_reached']} not reached)" if row["not_reached"] else ""
            print(f"{row['algo']:>6} {row['seeds']:>5} {steps:>16.0f} ± {dsteps:<6.0f} {secs:>7.0f} ± {dsecs:<5.0f}"
                  f" {row['median_steps_per_s']:>15}{missed}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--algos", nargs="+", default=["sac", "sbx", "hsac"], help="of sac, sbx, hsac, ddpg, hddpg, or NAME=ALGO:JSON"
    )
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--timesteps", type=int, default=30_000)
    parser.add_argument("--eval-freq", type=int, default=2_500)
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--threshold", type=float, default=0.9)
    parser.add_argument("--patience", type=int, default=2, help="stop after this many evaluations at the threshold")
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--summarise-only", action="store_true", help="reprint OUT/reach_time.json and add its summary")
    args = parser.parse_args()
    if args.summarise_only:
        path = args.out / "reach_time.json"
        data = json.loads(path.read_text())
        data["summary"] = summarise(data["results"])
        report(data["results"], data["summary"])
        path.write_text(json.dumps(data, indent=2))
        return
    import torch as th

    import sb3_hier  # noqa: F401  (registers the env ids)

    th.set_num_threads(1)
    os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
    results = [run_one(algo, seed, args) for seed in args.seeds for algo in args.algos]
    summary = summarise(results)
    report(results, summary)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        (args.out / "reach_time.json").write_text(json.dumps({"commit": commit, "args": vars(args) | {"out": str(args.out)},
                                                              "summary": summary, "results": results}, indent=2))  # fmt: skip


if __name__ == "__main__":
    main()
