"""Learning curves: success rate vs env steps for HierarchicalSAC and flat SB3 SAC (several seeds), CSV + PNG.

Each run trains in chunks of ``--eval-freq`` steps and after each chunk evaluates the deterministic policy on the
same ``--eval-episodes`` seeded episodes (seeds 10000+k) for every algorithm and seed. Runs go one after another,
or ``--jobs 2`` at a time (one torch thread each). Results: ``OUT/curves.csv`` (one row per evaluation),
``OUT/summary.json`` and ``OUT/learning_curves.png`` (mean over seeds, shaded min–max).

    python benchmarks/learning.py --env sb3_hier/PointMass-v0 --timesteps 30000 --seeds 0 1 2 --jobs 2 \
        --out docs/results/pointmass
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any


def run_one(algo: str, env_id: str, seed: int, args: dict[str, Any]) -> list[dict[str, Any]]:
    import torch as th
    from stable_baselines3 import SAC

    import sb3_hier  # noqa: F401
    from sb3_hier import HierarchicalSAC
    from sb3_hier.common.evaluation import evaluate_success

    th.set_num_threads(1)
    common = dict(policy_kwargs={"net_arch": args["net_arch"]}, seed=seed, learning_starts=args["learning_starts"], verbose=0)
    if algo in ("hsac", "hsac-overlap"):
        # hsac-overlap: each round of updates runs while the env steps, so every action is one update stale; with an
        # in-process env the learning is exactly that of a SubprocVecEnv run, only without its speed-up
        model = HierarchicalSAC("MlpPolicy", env_id, overlap_updates_with_env=algo == "hsac-overlap", **common)
    elif algo == "sac":
        model = SAC("MlpPolicy", env_id, ent_coef=0.2, **common)
    else:
        raise ValueError(f"algo={algo!r}: expected 'hsac', 'hsac-overlap' or 'sac'")
    rows = []
    start = time.perf_counter()
    while model.num_timesteps < args["timesteps"]:
        model.learn(args["eval_freq"], reset_num_timesteps=False)
        result = evaluate_success(model, env_id, n_episodes=args["eval_episodes"], seed=10_000)
        train_success = sum(model.ep_success_buffer) / max(len(model.ep_success_buffer), 1)
        row = {
            "algo": algo,
            "seed": seed,
            "timesteps": model.num_timesteps,
            "wall_s": round(time.perf_counter() - start, 1),
            "success_rate": result["success_rate"],
            "mean_return": result["mean_return"],
            "train_success_rate": round(train_success, 3),
        }
        print(json.dumps(row), flush=True)
        rows.append(row)
    return rows


def plot(rows: list[dict[str, Any]], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for algo in sorted({r["algo"] for r in rows}):
        steps = sorted({r["timesteps"] for r in rows if r["algo"] == algo})
        for ax, key in zip(axes, ("success_rate", "mean_return", "train_success_rate")):
            values = np.array(
                [[r[key] for r in rows if r["algo"] == algo and r["timesteps"] == s] for s in steps], dtype=object
            )
            mean = np.array([np.mean(v) for v in values])
            low = np.array([np.min(v) for v in values])
            high = np.array([np.max(v) for v in values])
            n_seeds = len({r["seed"] for r in rows if r["algo"] == algo})
            ax.plot(steps, mean, label=f"{algo} ({n_seeds} seeds)")
            ax.fill_between(steps, low, high, alpha=0.2)
    axes[0].set_ylabel("evaluation success rate")
    axes[1].set_ylabel("evaluation return")
    axes[2].set_ylabel("training-episode success (last 100, stochastic)")
    for ax in axes:
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="sb3_hier/PointMass-v0")
    parser.add_argument("--algos", nargs="+", default=["hsac", "sac"], choices=["hsac", "hsac-overlap", "sac"])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--timesteps", type=int, default=30_000)
    parser.add_argument("--eval-freq", type=int, default=2_500)
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--learning-starts", type=int, default=1_000)
    parser.add_argument("--net-arch", type=int, nargs="+", default=[64, 64])
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path("docs/results/pointmass"))
    parser.add_argument(
        "--from-log",
        type=Path,
        default=None,
        help="do not train: rebuild CSV, summary and plot from the JSON lines a previous run printed",
    )
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    config = {k: v for k, v in vars(args).items() if k not in ("out", "from_log")}
    runs = [(algo, seed) for seed in args.seeds for algo in args.algos]
    rows: list[dict[str, Any]] = []
    if args.from_log is not None:
        for line in args.from_log.read_text().splitlines():
            if line.startswith("{") and '"timesteps"' in line and '"algo"' in line:
                rows.append(json.loads(line))
    else:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            futures = [pool.submit(run_one, algo, args.env, seed, config) for algo, seed in runs]
            for future in futures:
                rows.extend(future.result())
    with open(args.out / "curves.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    final = {}
    for algo in args.algos:
        mine = [r for r in rows if r["algo"] == algo]
        if not mine:
            continue
        last = [r for r in mine if r["timesteps"] == max(x["timesteps"] for x in mine)]
        final[algo] = {
            "final_timesteps": last[0]["timesteps"],
            "final_success_mean": sum(r["success_rate"] for r in last) / len(last),
            "final_success_per_seed": {r["seed"]: r["success_rate"] for r in last},
            "seeds": sorted({r["seed"] for r in mine}),
        }
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    summary = {"config": {**config, "out": str(args.out)}, "final": final, "commit": commit}
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    plot(rows, args.out / "learning_curves.png", f"{args.env}: HierarchicalSAC vs SAC (nets {args.net_arch})")
    print(json.dumps(final, indent=2))


if __name__ == "__main__":
    main()
