"""Success rate of the scripted OSC expert per task, with and without the force disturbance.

Usage (figures in docs/benchmarks_envs.md were produced with exactly this):

    python benchmarks/expert_success.py --tasks Reach Lift PickPlace Stack --forces 0 5 10 15 --episodes 50

Episode k of every configuration is reset with seed k, so all force levels see the same initial states and targets.
"""

from __future__ import annotations

import argparse
import json
import time

from sb3_hier.envs.experts import evaluate_expert
from sb3_hier.envs.panda import PandaEnv
from sb3_hier.envs.wrappers import ForceDisturbance


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", default=["Reach", "Lift"])
    parser.add_argument("--forces", nargs="+", type=float, default=[0.0, 5.0, 10.0, 15.0])
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--horizon", type=int, default=200)
    parser.add_argument("--controller", default="OSC_POSITION")
    parser.add_argument("--probability", type=float, default=0.1, help="ForceDisturbance push probability per step")
    parser.add_argument("--duration", type=int, default=5, help="ForceDisturbance push duration, steps")
    parser.add_argument("--json", default=None, help="append one JSON line per configuration to this file")
    args = parser.parse_args()

    print("| task | force (N) | success at end | success at any step | mean return | episodes | wall (s) |")
    print("|---|---|---|---|---|---|---|")
    for task in args.tasks:
        for force in args.forces:
            env = ForceDisturbance(
                PandaEnv(task, controller=args.controller, horizon=args.horizon),
                force,
                probability=args.probability,
                duration=args.duration,
            )
            t0 = time.perf_counter()
            res = evaluate_expert(env, n_episodes=args.episodes, seed=0)
            wall = time.perf_counter() - t0
            env.close()
            print(
                f"| {task} | {force:g} | {res['success_rate']:.2f} | {res['ever_success_rate']:.2f} | "
                f"{res['mean_return']:.1f} | {args.episodes} | {wall:.0f} |",
                flush=True,
            )
            if args.json:
                with open(args.json, "a") as f:
                    row = dict(task=task, force=force, controller=args.controller, horizon=args.horizon, **res)
                    f.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
