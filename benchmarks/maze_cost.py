"""CPU time per env step of the manager schedules: SB3 SAC, HSAC with the seed's Table 1 schedule, HSAC defaults.

One process, one torch thread, the three models timed one after the other in the same run (CPU clock of this
process: robust to other jobs on the machine, unlike wall time). Each model first learns past its warm-up, then
``--repeats`` × ``--steps`` more steps are timed; the median per step is printed with the ratio to SB3 SAC::

    OMP_NUM_THREADS=1 python benchmarks/maze_cost.py --env sb3_hier/PointMass-v0 --net-arch 256 256

``--buffer-steps N`` times the steps once N warm-up steps fill the buffers, after ``--settle`` further training steps.
``--manager-batch-sizes 32 16`` adds one row per size: the defaults with ``manager_kwargs={"batch_size": size}`` (fewer
transitions to relabel per manager update); ``--manager-train-freqs 2 4`` one row per N: the manager trained at every
N-th round of the worker (``manager_kwargs={"train_freq": N}``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable
from typing import Any


def cpu_ms_per_step(model: Any, warmup_steps: int, steps: int, repeats: int) -> list[float]:
    """CPU milliseconds of this process per env step of ``model.learn``, ``repeats`` times over ``steps`` steps.

    Shared by this script and ``per_step_regression.py`` (whose child processes import it), so both time alike.

    :param model: an SB3 / sb3_hier off-policy model, not yet trained.
    :param warmup_steps: steps learned first, untimed (the warm-up and any settling of caches).
    :param steps: env steps per timed repeat.
    :param repeats: timed repeats.
    """
    model.learn(warmup_steps)
    times = []
    for _ in range(repeats):
        start = time.process_time()
        model.learn(steps, reset_num_timesteps=False)
        times.append((time.process_time() - start) / steps * 1e3)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="sb3_hier/PointMass-v0")
    parser.add_argument("--net-arch", type=int, nargs="+", default=[256, 256])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--buffer-steps", type=int, default=200, help="warm-up (learning_starts) before training")
    parser.add_argument("--settle", type=int, default=100, help="training steps after the warm-up, before timing")
    parser.add_argument("--manager-batch-sizes", type=int, nargs="*", default=[], help="extra rows: the defaults with these")
    parser.add_argument(
        "--manager-train-freqs", type=int, nargs="*", default=[], help="extra rows: the manager trained every N rounds"
    )
    args = parser.parse_args()

    import torch as th
    from stable_baselines3 import SAC

    import sb3_hier  # noqa: F401
    from sb3_hier import HierarchicalSAC

    th.set_num_threads(1)

    def common() -> dict:  # a fresh dict each time: SB3 adds its own keys to policy_kwargs in place
        return {"learning_starts": args.buffer_steps, "seed": 0, "policy_kwargs": {"net_arch": list(args.net_arch)}}

    table1 = {"gradient_steps": -1, "learning_rate": 1e-4}  # the seed paper's Table 1 manager schedule
    makers: dict[str, Callable[[], Any]] = {
        "sac": lambda: SAC("MlpPolicy", args.env, **common()),
        "hsac-table1-schedule": lambda: HierarchicalSAC("MlpPolicy", args.env, **common(), manager_kwargs=table1),
        "hsac": lambda: HierarchicalSAC("MlpPolicy", args.env, **common()),
    }

    def with_manager_batch(size: int) -> Callable[[], Any]:
        return lambda: HierarchicalSAC("MlpPolicy", args.env, **common(), manager_kwargs={"batch_size": size})

    def with_manager_train_freq(freq: int) -> Callable[[], Any]:
        return lambda: HierarchicalSAC("MlpPolicy", args.env, **common(), manager_kwargs={"train_freq": freq})

    for size in args.manager_batch_sizes:
        makers[f"hsac-manager-batch-{size}"] = with_manager_batch(size)
    for freq in args.manager_train_freqs:
        makers[f"hsac-manager-every-{freq}"] = with_manager_train_freq(freq)
    result = {}
    manager_batch_sizes = {}  # what each row's model really used (the test checks the per-size rows)
    for name, make in makers.items():
        model = make()
        result[name] = statistics.median(cpu_ms_per_step(model, args.buffer_steps + args.settle, args.steps, args.repeats))
        manager_config = getattr(model, "manager_config", None)  # HierarchicalSAC's checked manager options
        manager_batch_sizes[name] = None if manager_config is None else manager_config.batch_size
    base = result["sac"]
    per_step = {k: round(v, 2) for k, v in result.items()}
    setting = {"env": args.env, "net_arch": args.net_arch, "buffer_steps": args.buffer_steps}
    print(
        json.dumps(
            {
                **setting,
                "settle": args.settle,
                "ms_cpu_per_step": per_step,
                "manager_batch_size": manager_batch_sizes,
            }
        )
    )
    for name, ms in result.items():
        print(f"{name:22s} {ms:7.2f} ms CPU / env step   {ms / base:5.2f}x SB3 SAC")


if __name__ == "__main__":
    main()
