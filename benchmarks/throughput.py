"""Training throughput: env steps/s during ``learn()`` of HierarchicalSAC vs SB3 SAC (and sbx SAC), side by side.

All algorithms get the same env, network sizes, batch size and gradient steps (one worker step per env step, as
SB3 SAC); each repeat times ``learn()`` after a warm-up that fills the buffers past ``learning_starts`` (and, for
sbx, compiles its jitted update). Prints a table of medians over the repeats and the wall-time-per-step ratios, and
writes JSON with ``--out``. ``sbx`` (the JAX port of SB3, ``pip install -e ".[bench]"``) is timed when installed.

    python benchmarks/throughput.py                       # point-mass env, 256x256, 3 repeats
    python benchmarks/throughput.py --env Pendulum-v1 --steps 1000 --repeats 5 --out docs/results/throughput.json
    python benchmarks/throughput.py --env sb3_hier/PandaLift-v0 --env-kwarg controller=OSC_POSE --algos sac hsac sbx
    python benchmarks/throughput.py --env sb3_hier/PandaLift-v0 --algos sbx hsac hsac-overlap

``hsac-overlap`` always steps its env in a ``SubprocVecEnv`` (the overlap needs a second process); the others use
a ``DummyVecEnv``, their fastest, unless ``--subproc`` moves them there too.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import statistics
import subprocess
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import sb3_hier  # noqa: F401  (registers env ids)
from sb3_hier import HierarchicalSAC
from sb3_hier.experiments.config import parse_key_values

#: hsac: the defaults (autograd SAC step); hsac-closed-form: fused_updates="auto" (the closed-form step, HSAC's default
#: when docs/benchmarks.md §1c was measured, where it is called `hsac` and this one `hsac-autograd`); hsac-overlap:
#: overlap_updates_with_env=True with the closed-form step (polls the env after every layer); hsac-unfused: torch's
#: for-loop Adam (HSAC before the fused-Adam fix)
ALGOS = ["sac", "hsac", "hsac-closed-form", "hsac-overlap", "hsac-unfused", "sbx"]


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
    return HierarchicalSAC(
        "MlpPolicy",
        env,
        overlap_updates_with_env=algo == "hsac-overlap",
        fused_updates="auto" if algo in ("hsac-closed-form", "hsac-overlap") else False,
        **goal_kwargs,
        **common,
    )


class PhaseTimer:
    """Accumulates time per named phase by wrapping methods of live objects (profiling without a profiler)."""

    clock = time.perf_counter

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    def wrap(self, obj: Any, method: str, phase: str) -> None:
        original = getattr(obj, method)

        def timed(*a: Any, **kw: Any) -> Any:
            t0 = PhaseTimer.clock()
            try:
                return original(*a, **kw)
            finally:
                self.seconds[phase] = self.seconds.get(phase, 0.0) + PhaseTimer.clock() - t0

        setattr(obj, method, timed)


def instrument(model: Any) -> PhaseTimer:
    """Time the hot paths of one learn() call: env step, action selection, updates, relabeling, buffers."""
    import sb3_hier.common.hierarchy as hierarchy

    timer = PhaseTimer()
    env = model.get_env()
    # step_async + step_wait rather than step: with overlap_updates_with_env the updates run between the two, and
    # what is left in step_wait is the env time the updates did not hide
    timer.wrap(env, "step_async", "env step")
    timer.wrap(env, "step_wait", "env step")
    timer.wrap(model, "_sample_action", "action selection")
    timer.wrap(model, "_store_transition", "store transition")
    timer.wrap(model.replay_buffer, "sample", "buffer sample")
    if not isinstance(model, SAC | HierarchicalSAC):
        return timer  # sbx: its update is one jitted call inside train(); only env and buffers are comparable
    if isinstance(model, HierarchicalSAC):
        timer.wrap(model, "_worker_gradient_step", "worker update")
        timer.wrap(model, "_manager_gradient_step", "manager update (incl. relabel)")
        timer.wrap(model.manager_buffer, "sample", "buffer sample")
        original = hierarchy.relabel_goals

        def relabel(*a: Any, **kw: Any) -> Any:
            t0 = PhaseTimer.clock()
            try:
                return original(*a, **kw)
            finally:
                timer.seconds["relabeling"] = timer.seconds.get("relabeling", 0.0) + PhaseTimer.clock() - t0

        hierarchy.relabel_goals = relabel  # type: ignore[assignment]
    else:
        timer.wrap(model, "train", "worker update")
    return timer


def time_learn(algo: str, env_id: str, args: argparse.Namespace, seed: int) -> tuple[float, dict[str, float]]:
    model = make_model(algo, env_id, args, seed)
    model.learn(args.learning_starts + args.warmup)  # buffers past learning_starts, first updates done
    timer = instrument(model) if args.profile else None
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    start = clock()
    model.learn(args.steps, reset_num_timesteps=False)
    elapsed = clock() - start
    model.get_env().close()
    phases = {k: 1000 * v / args.steps for k, v in timer.seconds.items()} if timer else {}
    if timer:
        import sb3_hier.common.hierarchy as hierarchy
        from sb3_hier.common.relabel import relabel_goals

        hierarchy.relabel_goals = relabel_goals  # undo the instrumentation
        phases["total"] = 1000 * elapsed / args.steps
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
    parser.add_argument("--profile", action="store_true", help="also print ms per step spent in each phase")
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
    if args.clock == "cpu":
        PhaseTimer.clock = time.process_time  # type: ignore[assignment]

    results: dict[str, list[float]] = {algo: [] for algo in args.algos}
    profiles: dict[str, list[dict[str, float]]] = {algo: [] for algo in args.algos}
    for repeat in range(args.repeats):
        # interleave the algorithms so slow drifts of the machine hit both alike
        for algo in args.algos:
            sps, phases = time_learn(algo, args.env, args, seed=repeat)
            results[algo].append(sps)
            profiles[algo].append(phases)
            print(f"repeat {repeat}  {algo:5s} {sps:7.1f} steps/s", flush=True)

    medians = {algo: statistics.median(v) for algo, v in results.items()}
    threads = th.get_num_threads()
    print(f"\nenv={args.env} net={args.net_arch} batch={args.batch_size} torch_threads={threads} clock={args.clock}")
    print(f"{'algo':6s} {'median steps/s':>15s} {'ms/step':>8s}  repeats")
    for algo, v in results.items():
        print(f"{algo:6s} {medians[algo]:15.1f} {1000 / medians[algo]:8.2f}  {', '.join(f'{x:.1f}' for x in v)}")
    profile_medians: dict[str, dict[str, float]] = {}
    if args.profile:
        print("\nms per env step by phase (median over repeats; phases nest: relabeling is inside manager update)")
        for algo, runs in profiles.items():
            keys = list(runs[0])
            profile_medians[algo] = {k: statistics.median(r.get(k, 0.0) for r in runs) for k in keys}
            print(f"  {algo}: " + ", ".join(f"{k} {v:.2f}" for k, v in profile_medians[algo].items()))
    for fast in ("hsac", "hsac-closed-form", "hsac-overlap", "hsac-unfused"):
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
