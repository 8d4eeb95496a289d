"""Training throughput: env steps/s during ``learn()`` of HierarchicalSAC vs SB3 SAC (and sbx SAC), side by side.

All algorithms get the same env, network sizes, batch size and gradient steps (one worker step per env step, as
SB3 SAC); each repeat times ``learn()`` after a warm-up that fills the buffers past ``learning_starts`` (and, for
sbx, compiles its jitted update). Prints a table of medians over the repeats and the wall-time-per-step ratios, and
writes JSON with ``--out``. ``sbx`` (the JAX port of SB3, ``pip install -e ".[bench]"``) is timed when installed.

    python benchmarks/throughput.py                       # point-mass env, 256x256, 3 repeats
    python benchmarks/throughput.py --env Pendulum-v1 --steps 1000 --repeats 5 --out runs/throughput/pendulum.json
    python benchmarks/throughput.py --env sb3_hier/PandaLift-v0 --env-kwarg controller=OSC_POSE --algos sac hsac sbx
    python benchmarks/throughput.py --env sb3_hier/PandaLift-v0 --algos sbx hsac hsac-overlap

``hsac-overlap`` always steps its env in a ``SubprocVecEnv`` (the overlap needs a second process); the others use
a ``DummyVecEnv``, their fastest, unless ``--subproc`` moves them there too.
"""

from __future__ import annotations

import argparse
import cProfile
import importlib.util
import json
import os
import platform
import pstats
import statistics
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import sb3_hier  # noqa: F401  (registers env ids)
from sb3_hier import HierarchicalSAC
from sb3_hier.common.relabel import relabel_goals
from sb3_hier.common.updates import sac_update
from sb3_hier.experiments.config import parse_key_values

#: hsac: the defaults; hsac-overlap: overlap_updates_with_env=True (the updates run while the env process steps);
#: hsac-unfused: torch's for-loop Adam instead of its fused kernel (policy_kwargs fused_optimizers=False)
ALGOS = ["sac", "hsac", "hsac-overlap", "hsac-unfused", "sbx"]


def _goal_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    env = gym.make(env_id, **env_kwargs)
    try:
        if getattr(env.unwrapped, "goal_spec", None) is not None:
            return {}
        # an env without a goal spec (e.g. Pendulum): sub-goals on every observation dim
        n = env.observation_space.shape[0]
        return {"goal_dims": list(range(n)), "goal_range": 1.0}
    finally:
        env.close()


def vec_env_name(algo: str, args: argparse.Namespace) -> str:
    # a SubprocVecEnv runs the simulator in a second process, which is what lets hsac-overlap hide env time behind
    # the gradient step; in-process stepping is the fastest choice for everything else
    return "SubprocVecEnv" if args.subproc or algo == "hsac-overlap" else "DummyVecEnv"


def make_model(algo: str, env_id: str, args: argparse.Namespace, seed: int):
    # one env object per model, built the same way for every algorithm
    vec_env_cls = SubprocVecEnv if vec_env_name(algo, args) == "SubprocVecEnv" else DummyVecEnv
    env = make_vec_env(env_id, n_envs=1, seed=seed, env_kwargs=args.env_kwargs, vec_env_cls=vec_env_cls)
    common = dict(
        learning_starts=args.learning_starts,
        batch_size=args.batch_size,
        train_freq=1,
        gradient_steps=1,
        policy_kwargs={"net_arch": args.net_arch},
        seed=seed,
        verbose=0,
    )
    if algo == "sac":
        return SAC("MlpPolicy", env, ent_coef=0.2, **common)
    if algo == "sbx":
        from sbx import SAC as SbxSAC

        return SbxSAC("MlpPolicy", env, ent_coef=0.2, **common)
    goal_kwargs = _goal_kwargs(env_id, args.env_kwargs)
    common["policy_kwargs"] = {**common["policy_kwargs"], "fused_optimizers": algo != "hsac-unfused"}
    return HierarchicalSAC("MlpPolicy", env, overlap_updates_with_env=algo == "hsac-overlap", **goal_kwargs, **common)


def profile_learn(model: Any, steps: int, timer: Callable[[], float]) -> dict[str, float]:
    """Milliseconds per env step in each phase of one more ``learn(steps)``, measured with :mod:`cProfile`.

    The phases are public callables, found in the profile by their code: the vec env's ``step_async`` + ``step_wait``
    (with ``overlap_updates_with_env``, what is left of the env step after the updates hid part of it), the replay
    buffer's ``sample``, SB3 ``SAC.train`` (flat SAC), and for HierarchicalSAC the SAC step both levels take
    (:func:`sb3_hier.common.updates.sac_update`) and the off-policy correction
    (:func:`sb3_hier.common.relabel.relabel_goals`). Deterministic profiling adds its own cost to every Python call,
    so the profiled run is slower than the timed one: compare phases with each other and with ``total`` (the profiled
    run's own time per step), not with the steps/s figure.

    :param model: a model already past ``learning_starts``.
    :param steps: env steps to profile.
    :param timer: the profiler's clock (``time.perf_counter`` or ``time.process_time``).
    """
    env = model.get_env()
    phases: dict[str, list[Callable[..., Any]]] = {
        "env step": [type(env).step_async, type(env).step_wait],
        "buffer sample": [type(model.replay_buffer).sample],
    }
    if isinstance(model, HierarchicalSAC):
        phases["SAC updates (both levels)"] = [sac_update]
        phases["relabeling"] = [relabel_goals]
    elif isinstance(model, SAC):
        phases["SAC updates"] = [SAC.train]
    profiler = cProfile.Profile(timer)
    start = timer()
    profiler.enable()
    model.learn(steps, reset_num_timesteps=False)
    profiler.disable()
    total = timer() - start
    # (file, line, name) -> (calls, primitive calls, own time, cumulative time, callers), as pstats itself reads it
    stats = pstats.Stats(profiler).stats  # type: ignore[attr-defined]

    def cumulative(fn: Callable[..., Any]) -> float:
        code = fn.__code__
        return stats.get((code.co_filename, code.co_firstlineno, code.co_name), (0, 0, 0.0, 0.0))[3]

    out = {name: 1000 * sum(cumulative(fn) for fn in fns) / steps for name, fns in phases.items()}
    out["total"] = 1000 * total / steps
    return out


def time_learn(algo: str, env_id: str, args: argparse.Namespace, seed: int) -> tuple[float, dict[str, float]]:
    """Env steps/s of ``learn(args.steps)`` after the warm-up, and (``--profile``) the phases of a further profiled run."""
    model = make_model(algo, env_id, args, seed)
    model.learn(args.learning_starts + args.warmup)  # buffers past learning_starts, first updates done
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    start = clock()
    model.learn(args.steps, reset_num_timesteps=False)
    elapsed = clock() - start
    phases = profile_learn(model, args.steps, clock) if args.profile else {}
    model.get_env().close()
    return args.steps / elapsed, phases


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="sb3_hier/PointMass-v0")
    parser.add_argument("--steps", type=int, default=1000, help="timed env steps per run")
    parser.add_argument("--warmup", type=int, default=200, help="untimed training steps before timing")
    parser.add_argument("--learning-starts", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--net-arch", type=int, nargs="+", default=[256, 256])
    parser.add_argument("--threads", type=int, default=None, help="torch threads (default: torch's choice)")
    parser.add_argument(
        "--algos",
        nargs="+",
        default=None,
        choices=ALGOS,
        help="default: sac hsac, plus sbx when sbx-rl is installed; hsac-overlap = overlap_updates_with_env=True",
    )
    parser.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="gym.make kwargs")
    parser.add_argument(
        "--subproc", action="store_true", help="run every env in a SubprocVecEnv (default: DummyVecEnv, except hsac-overlap)"
    )
    parser.add_argument(
        "--clock",
        choices=["wall", "cpu"],
        default="wall",
        help="wall: real time (needs a quiet machine); cpu: this process's CPU time, robust when other jobs share the "
        "cores (meaningful with --threads 1 and an in-process env)",
    )
    parser.add_argument(
        "--profile", action="store_true", help="after each timed run, profile one more and print ms per step by phase"
    )
    parser.add_argument("--out", type=Path, default=None, help="write the results as JSON here")
    args = parser.parse_args()
    args.env_kwargs = parse_key_values(args.env_kwarg, "--env-kwarg")
    if args.algos is not None and "hsac-overlap" in args.algos and args.clock == "cpu":
        parser.error("hsac-overlap steps its env in a second process, which --clock cpu would not count: use --clock wall")
    if args.subproc and args.clock == "cpu":
        parser.error("--subproc with --clock cpu would not count the env process's time: use --clock wall")
    if args.algos is None:
        args.algos = ["sac", "hsac"] + (["sbx"] if importlib.util.find_spec("sbx") else [])
    if args.threads:
        th.set_num_threads(args.threads)
    spin_settings = {k: os.environ[k] for k in ("GOMP_SPINCOUNT", "OMP_WAIT_POLICY") if k in os.environ}
    if "hsac-overlap" in args.algos and not spin_settings and th.get_num_threads() > 1:
        print(
            "note: hsac-overlap without GOMP_SPINCOUNT: torch's idle OpenMP thread keeps spinning on the env's core after "
            "each parallel region (see docs/benchmarks.md); GOMP_SPINCOUNT=20000 before starting Python avoids it",
            flush=True,
        )
    results: dict[str, list[float]] = {algo: [] for algo in args.algos}
    profiles: dict[str, list[dict[str, float]]] = {algo: [] for algo in args.algos}
    for repeat in range(args.repeats):
        # interleave the algorithms so slow drifts of the machine hit both alike
        for algo in args.algos:
            sps, phases = time_learn(algo, args.env, args, seed=repeat)
            results[algo].append(sps)
            profiles[algo].append(phases)
            print(f"repeat {repeat}  {algo:12s} {sps:7.1f} steps/s", flush=True)

    medians = {algo: statistics.median(v) for algo, v in results.items()}
    threads = th.get_num_threads()
    print(f"\nenv={args.env} net={args.net_arch} batch={args.batch_size} torch_threads={threads} clock={args.clock}")
    print(f"{'algo':12s} {'median steps/s':>15s} {'ms/step':>8s}  repeats")
    for algo, v in results.items():
        print(f"{algo:12s} {medians[algo]:15.1f} {1000 / medians[algo]:8.2f}  {', '.join(f'{x:.1f}' for x in v)}")
    profile_medians: dict[str, dict[str, float]] = {}
    if args.profile:
        print("\nms per env step by phase, profiled run (median over repeats; see profile_learn)")
        for algo, runs in profiles.items():
            keys = list(runs[0])
            profile_medians[algo] = {k: statistics.median(r.get(k, 0.0) for r in runs) for k in keys}
            print(f"  {algo}: " + ", ".join(f"{k} {v:.2f}" for k, v in profile_medians[algo].items()))
    for fast in ("hsac", "hsac-overlap", "hsac-unfused"):
        for base in ("sac", "sbx"):
            if fast in medians and base in medians:
                print(f"{fast} wall time per step = {medians[base] / medians[fast]:.2f} x {base}'s")
    if args.out:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        args.out.parent.mkdir(parents=True, exist_ok=True)
        payload = {
            "env": args.env,
            "env_kwargs": args.env_kwargs,
            "vec_env": {algo: vec_env_name(algo, args) for algo in args.algos},
            "net_arch": args.net_arch,
            "batch_size": args.batch_size,
            "steps": args.steps,
            "repeats": args.repeats,
            "torch_threads": th.get_num_threads(),
            "openmp_env": spin_settings,
            "clock": args.clock,
            "steps_per_s": results,
            "median_steps_per_s": medians,
            "profile_ms_per_step": profile_medians,
            "commit": commit,
            "machine": platform.processor() or platform.machine(),
        }
        args.out.write_text(json.dumps(payload, indent=2))


if __name__ == "__main__":
    main()
