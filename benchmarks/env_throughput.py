"""Env steps per second of the robosuite Panda tasks: raw robosuite vs the project's env, wrappers, vectorised.

For each task it measures, with the same pre-drawn random actions and the same underlying robosuite object:

* ``raw``        – ``robosuite_env.step(a)`` of the robosuite env PandaEnv builds, robosuite as shipped (reference);
* ``PandaEnv, stock controller`` – ``PandaEnv(cache_action_limits=False).step(a)``: the adapter alone
  (adapter overhead = 1 − this / raw; target ≤ 5 %);
* ``PandaEnv (default)`` – with the cached controller limits (``cache_action_limits=True``, bit-identical physics);
* ``+force``     – ``ForceDisturbance(PandaEnv, 10 N)`` with its default schedule;
* ``subproc×2``  – ``SubprocVecEnv`` with two PandaEnvs, total env steps/s over both;
* ``mj_step``    – bare ``mujoco.mj_step`` on the task's compiled model, and that divided by the substeps per
  control step (``500 Hz / control_freq``): the physics-only ceiling of control steps/s.

Each figure is the median of ``--repeats`` runs of ``--steps`` steps (resets excluded; raw/PandaEnv/force runs are
interleaved so drifting machine load hits them alike). ``--flags`` adds the configuration table (controllers,
lite_physics, reset cost). Run it alone on the machine, e.g.::

    flock -x /work/bench.lock python benchmarks/env_throughput.py --repeats 3 --steps 300 --flags
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
from stable_baselines3.common.vec_env import SubprocVecEnv

from sb3_hier.envs.panda import TASKS, PandaEnv
from sb3_hier.envs.wrappers import ForceDisturbance


def _actions(n: int, dim: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, (n, dim)).astype(np.float32)


#: Clock for the single-process figures: wall time (``perf_counter``) or this process's CPU time
#: (``process_time``), which a busy shared machine disturbs far less (set by ``--clock``).
CLOCK: Callable[[], float] = time.perf_counter


def _rate(step: Callable[[np.ndarray], Any], actions: np.ndarray) -> float:
    t0 = CLOCK()
    for a in actions:
        step(a)
    return len(actions) / (CLOCK() - t0)


def _env_rates(task: str, steps: int, repeats: int, **env_kwargs: Any) -> dict[str, float]:
    # horizon > steps: no episode ends inside a timed run, so no reset is timed.
    stock = PandaEnv(task, horizon=steps + 1, cache_action_limits=False, **env_kwargs)  # robosuite as shipped
    fast = PandaEnv(task, horizon=steps + 1, **env_kwargs)  # the default (cached controller limits)
    forced = ForceDisturbance(fast, 10.0)
    acts = _actions(steps, stock.action_space.shape[0])
    rs = stock.robosuite_env
    runs: dict[str, list[float]] = {"raw": [], "PandaEnv_stock": [], "PandaEnv": [], "+force": []}
    for r in range(repeats):
        stock.reset(seed=r)
        runs["raw"].append(_rate(lambda a: rs.step(a.astype(np.float64)), acts))
        stock.reset(seed=r)
        runs["PandaEnv_stock"].append(_rate(stock.step, acts))
        fast.reset(seed=r)
        runs["PandaEnv"].append(_rate(fast.step, acts))
        forced.reset(seed=r)
        runs["+force"].append(_rate(forced.step, acts))
    out = {k: statistics.median(v) for k, v in runs.items()}

    # Physics ceiling: the same compiled model and data, stepped by MuJoCo alone (no controller, no observables).
    model, data = rs.sim.model._model, rs.sim.data._data
    n_substeps = int(round(rs.control_timestep / rs.model_timestep))
    mj = []
    for _ in range(repeats):
        n = 5000
        t0 = CLOCK()
        for _ in range(n):
            mujoco.mj_step(model, data)
        mj.append(n / (CLOCK() - t0))
    out["mj_step"] = statistics.median(mj)
    out["mj_ctrl"] = out["mj_step"] / n_substeps
    out["substeps"] = float(n_substeps)
    stock.close()
    fast.close()
    return out


def _make(task: str, horizon: int) -> Callable[[], PandaEnv]:
    def thunk() -> PandaEnv:
        return PandaEnv(task, horizon=horizon)

    return thunk


def _subproc_rate(task: str, steps: int, repeats: int) -> float:
    vec = SubprocVecEnv([_make(task, steps + 1), _make(task, steps + 1)])
    acts = _actions(steps, vec.action_space.shape[0])
    rates = []
    for r in range(repeats):
        vec.seed(r)
        vec.reset()
        t0 = time.perf_counter()
        for a in acts:
            vec.step(np.stack([a, a]))
        rates.append(2 * steps / (time.perf_counter() - t0))
    vec.close()
    return statistics.median(rates)


def _reset_cost(task: str, repeats: int) -> dict[str, float]:
    env = PandaEnv(task, horizon=10)
    soft, hard = [], []
    for r in range(max(repeats, 5)):
        t0 = time.perf_counter()
        env.reset()
        soft.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        env.reset(seed=r)  # seeded reset = one hard reset (MjSim rebuilt)
        hard.append(time.perf_counter() - t0)
    env.close()
    return {"soft_ms": 1e3 * statistics.median(soft), "hard_ms": 1e3 * statistics.median(hard)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=list(TASKS))
    parser.add_argument("--steps", type=int, default=300, help="timed steps per run")
    parser.add_argument("--repeats", type=int, default=3, help="runs per figure (median reported)")
    parser.add_argument("--no-subproc", action="store_true", help="skip the SubprocVecEnv measurement")
    parser.add_argument("--flags", action="store_true", help="also time controllers, lite_physics and resets (Lift)")
    parser.add_argument(
        "--clock",
        choices=["wall", "cpu"],
        default="wall",
        help="wall time, or this process's CPU time for the single-process figures (SubprocVecEnv is always wall)",
    )
    args = parser.parse_args()
    global CLOCK
    CLOCK = time.perf_counter if args.clock == "wall" else time.process_time
    if args.repeats < 1 or args.steps < 1:
        parser.error("--repeats and --steps must be >= 1")

    print(
        f"steps/s ({args.clock} clock), median of {args.repeats} runs x {args.steps} steps, JOINT_TORQUE, lite_physics, "
        "control 20 Hz\n"
    )
    print(
        "| task | raw robosuite | PandaEnv, stock controller | adapter overhead | PandaEnv (default) | speed-up vs raw "
        "| + ForceDisturbance 10 N | SubprocVecEnv(2) total | mj_step/s | mj_step / substeps |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for task in args.tasks:
        r = _env_rates(task, args.steps, args.repeats)
        sub = float("nan") if args.no_subproc else _subproc_rate(task, args.steps, args.repeats)
        overhead = 100.0 * (1.0 - r["PandaEnv_stock"] / r["raw"])
        speedup = 100.0 * (r["PandaEnv"] / r["raw"] - 1.0)
        print(
            f"| {task} | {r['raw']:.1f} | {r['PandaEnv_stock']:.1f} | {overhead:+.1f} % | {r['PandaEnv']:.1f} "
            f"| {speedup:+.1f} % | {r['+force']:.1f} | {sub:.1f} | {r['mj_step']:.0f} "
            f"| {r['mj_ctrl']:.0f} ({r['substeps']:.0f} substeps) |",
            flush=True,
        )

    if args.flags:
        print("\nLift, PandaEnv steps/s per configuration (same protocol)\n")
        print("| controller | lite_physics | raw robosuite | PandaEnv (default) |")
        print("|---|---|---|---|")
        for controller in ("JOINT_TORQUE", "OSC_POSE", "OSC_POSITION"):
            for lite in (True, False):
                r = _env_rates("Lift", args.steps, args.repeats, controller=controller, lite_physics=lite)
                print(f"| {controller} | {lite} | {r['raw']:.1f} | {r['PandaEnv']:.1f} |", flush=True)
        print("\n| task | soft reset (ms) | hard reset / reset(seed=) (ms) |")
        print("|---|---|---|")
        for task in args.tasks:
            c = _reset_cost(task, args.repeats)
            print(f"| {task} | {c['soft_ms']:.1f} | {c['hard_ms']:.0f} |", flush=True)


if __name__ == "__main__":
    main()
