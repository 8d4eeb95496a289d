"""Learning curves on long-horizon mazes: HierarchicalSAC variants vs flat SAC, several seeds, mean ± 95% CI.

Each run trains in chunks of ``--eval-freq`` env steps; after each chunk it evaluates on the same seeded episodes
(seeds 10000+k) in up to three modes: ``det`` (both levels deterministic: what a user ships), ``stoch`` (both levels
sample; for flat SAC: the stochastic actor) and, for hierarchical agents, ``smgr`` (sampled sub-goals, deterministic
worker). A run appends one JSON line per evaluation to
``OUT/runs/<variant>_<seed>.jsonl`` and saves a checkpoint (model zip + replay buffers) in ``--checkpoint-dir``
(default: next to the log), so a killed run resumes where it stopped and a finished one is skipped (with
``--keep-buffers`` a finished run keeps its buffer too, so a later call with a larger ``--timesteps`` continues it).
``OUT/summary.json`` has the final figures and steps to 90% deterministic success; ``OUT/curves.png`` the curves.
With ``--out results/...`` give a ``--checkpoint-dir`` outside ``results/``: results hold data, not model binaries.

A variant is ``NAME=ALGO:JSON`` (ALGO one of hsac, hddpg, sac, ddpg; JSON the constructor kwargs, per-level options
nested in ``manager_kwargs`` / ``worker_kwargs`` as in the constructor), or a preset name (see ``PRESETS``)::

    OMP_NUM_THREADS=1 python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 0 1 2 --timesteps 50000 --jobs 2 \
        --variants sac hsac 'hiro=hsac:{"manager_kwargs": {"gradient_steps": -1}}' \
        --out results/maze/umaze --checkpoint-dir runs/maze/umaze
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

#: preset variants: name -> (algorithm, constructor kwargs)
PRESETS: dict[str, tuple[str, dict[str, Any]]] = {
    "sac": ("sac", {"ent_coef": "auto"}),
    "ddpg": ("ddpg", {}),
    "hsac": ("hsac", {}),
    "hddpg": ("hddpg", {}),
}


def parse_variant(text: str) -> tuple[str, str, dict[str, Any]]:
    """``NAME=ALGO:JSON`` or a preset name -> (name, algo, kwargs)."""
    if "=" not in text:
        if text not in PRESETS:
            raise ValueError(f"variant {text!r}: not a preset ({sorted(PRESETS)}); use NAME=ALGO:JSON")
        return (text, *PRESETS[text])
    name, spec = text.split("=", 1)
    algo, _, kwargs = spec.partition(":")
    return name, algo, json.loads(kwargs or "{}")


def run_paths(out: Path, name: str, seed: int) -> tuple[Path, Path, Path]:
    """The evaluation log, model zip and replay-buffer pickle of one run (variant ``name``, ``seed``) under ``out``.

    Built by appending, not with ``Path.with_suffix``: a variant named ``range0.3`` would lose ``.3_<seed>`` and all
    its seeds would share one checkpoint.
    """
    stem = f"{name}_{seed}"
    return out / f"{stem}.jsonl", out / f"{stem}.zip", out / f"{stem}.pkl"


def make_model(
    algo: str, env_id: str, seed: int, kwargs: dict[str, Any], common: dict[str, Any], env_kwargs: dict[str, Any] | None = None
) -> Any:
    import gymnasium as gym
    import numpy as np
    from stable_baselines3 import DDPG, SAC
    from stable_baselines3.common.noise import NormalActionNoise

    from sb3_hier import HierarchicalDDPG, HierarchicalSAC

    policy_kwargs = {**common.get("policy_kwargs", {}), **kwargs.get("policy_kwargs", {})}
    kwargs = {**common, **kwargs, "policy_kwargs": policy_kwargs, "seed": seed}
    env = gym.make(env_id, **(env_kwargs or {}))
    policy = "MultiInputPolicy" if isinstance(env.observation_space, gym.spaces.Dict) else "MlpPolicy"
    if algo == "hsac":
        return HierarchicalSAC(policy, env, **kwargs)
    if algo == "hddpg":
        return HierarchicalDDPG(policy, env, **kwargs)
    if algo == "sac":
        return SAC(policy, env, **kwargs)
    if algo == "ddpg":
        model = DDPG(policy, env, **kwargs)
        n = model.action_space.shape[0]
        model.action_noise = NormalActionNoise(np.zeros(n), 0.1 * np.ones(n))
        return model
    raise ValueError(f"algo={algo!r}: expected hsac, hddpg, sac or ddpg")


def run_one(name: str, algo: str, kwargs: dict[str, Any], seed: int, args: dict[str, Any]) -> list[dict[str, Any]]:
    import gymnasium as gym
    import torch as th
    from stable_baselines3 import DDPG, SAC

    import sb3_hier  # noqa: F401
    from sb3_hier import HierarchicalDDPG, HierarchicalSAC
    from sb3_hier.common.evaluation import evaluate_success

    th.set_num_threads(1)
    out = Path(args["out"]) / "runs"
    checkpoints = Path(args["checkpoint_dir"]) if args.get("checkpoint_dir") else out
    out.mkdir(parents=True, exist_ok=True)
    checkpoints.mkdir(parents=True, exist_ok=True)
    log = run_paths(out, name, seed)[0]
    _, model_zip, buffer_pkl = run_paths(checkpoints, name, seed)
    rows = [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []
    if rows and rows[-1]["timesteps"] >= args["timesteps"]:
        return rows
    common = {
        "policy_kwargs": {"net_arch": args["net_arch"]},
        "learning_starts": args["learning_starts"],
        "buffer_size": args["timesteps"],
        "verbose": 0,
    }
    env_kwargs = args.get("env_kwargs") or {}
    eval_env = gym.make(args["env"], **env_kwargs)
    classes = {"hsac": HierarchicalSAC, "hddpg": HierarchicalDDPG, "sac": SAC, "ddpg": DDPG}
    if rows and model_zip.exists() and buffer_pkl.exists():
        env = make_model(algo, args["env"], seed, kwargs, common, env_kwargs).env
        model = classes[algo].load(model_zip, env=env)
        model.load_replay_buffer(buffer_pkl)
        rows = [r for r in rows if r["timesteps"] <= model.num_timesteps]
    else:  # fresh (a finished run asked for more steps starts again unless --keep-buffers kept its buffer)
        model, rows = make_model(algo, args["env"], seed, kwargs, common, env_kwargs), []
        log.unlink(missing_ok=True)
    wall = rows[-1]["wall_s"] if rows else 0.0
    while model.num_timesteps < args["timesteps"]:
        start = time.perf_counter()
        model.learn(args["eval_freq"], reset_num_timesteps=False)
        wall += time.perf_counter() - start
        row: dict[str, Any] = {"variant": name, "algo": algo, "seed": seed, "timesteps": model.num_timesteps}
        row["wall_s"] = round(wall, 1)
        modes: list[tuple[str, bool, bool | None]] = [("det", True, None), ("stoch", False, None)]
        if algo in ("hsac", "hddpg"):
            modes.append(("smgr", True, False))  # sampled sub-goals, deterministic worker
        for mode, deterministic, manager_deterministic in modes:
            result = evaluate_success(model, eval_env, args["eval_episodes"], 10_000, deterministic, manager_deterministic)
            row[f"{mode}_success"] = result["success_rate"]
            row[f"{mode}_return"] = round(result["mean_return"], 2)
        row["train_success"] = round(sum(model.ep_success_buffer) / max(len(model.ep_success_buffer), 1), 3)
        print(json.dumps(row), flush=True)
        rows.append(row)
        model.save(model_zip)
        model.save_replay_buffer(buffer_pkl)
        with open(log, "a") as f:
            f.write(json.dumps(row) + "\n")
    if not args.get("keep_buffers"):
        buffer_pkl.unlink(missing_ok=True)  # the model zip stays; the buffer is only for resuming
    return rows


def ci95(values: list[float]) -> tuple[float, float]:
    """Mean and half-width of the 95% confidence interval (Student t over seeds)."""
    import numpy as np
    from scipy import stats

    n = len(values)
    mean = float(np.mean(values))
    if n < 2:
        return mean, 0.0
    return mean, float(stats.t.ppf(0.975, n - 1) * np.std(values, ddof=1) / math.sqrt(n))


def summarise(rows: list[dict[str, Any]], threshold: float = 0.9) -> dict[str, Any]:
    summary: dict[str, Any] = {}
    for name in dict.fromkeys(r["variant"] for r in rows):
        mine = [r for r in rows if r["variant"] == name]
        seeds = sorted({r["seed"] for r in mine})
        last_step = min(max(r["timesteps"] for r in mine if r["seed"] == s) for s in seeds)
        last = [r for r in mine if r["timesteps"] == last_step]
        reached = {}
        for s in seeds:
            hits = [r["timesteps"] for r in mine if r["seed"] == s and r["det_success"] >= threshold]
            reached[s] = min(hits) if hits else None
        det, det_ci = ci95([r["det_success"] for r in last])
        stoch, stoch_ci = ci95([r["stoch_success"] for r in last])
        summary[name] = {
            "algo": mine[0]["algo"],
            "seeds": seeds,
            "final_timesteps": last_step,
            "final_det_success": [round(det, 3), round(det_ci, 3)],
            "final_stoch_success": [round(stoch, 3), round(stoch_ci, 3)],
            "steps_to_90_det": reached,
            "wall_s_per_run": round(sum(r["wall_s"] for r in last) / len(last), 1),
        }
    return summary


def markdown_table(results: dict[str, Any]) -> str:
    """One row per variant: final success (deterministic, stochastic; mean ± 95% CI), steps to 90%, wall time."""
    lines = [
        "| variant | seeds | steps | det. success | stoch. success | steps to 90% det. (per seed) | wall s / run |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, r in results.items():
        reached = ", ".join("—" if v is None else f"{v / 1000:g}k" for v in r["steps_to_90_det"].values())
        det, stoch = r["final_det_success"], r["final_stoch_success"]
        lines.append(
            f"| {name} | {len(r['seeds'])} | {r['final_timesteps']} | {det[0]:.2f} ± {det[1]:.2f} | "
            f"{stoch[0]:.2f} ± {stoch[1]:.2f} | {reached} | {r['wall_s_per_run']:.0f} |"
        )
    return "\n".join(lines) + "\n"


def plot(rows: list[dict[str, Any]], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    keys = (("det_success", "deterministic eval success"), ("stoch_success", "stochastic eval success"))
    keys += (("det_return", "deterministic eval return"),)
    for name in dict.fromkeys(r["variant"] for r in rows):
        mine = [r for r in rows if r["variant"] == name]
        steps = sorted({r["timesteps"] for r in mine})
        n_seeds = len({r["seed"] for r in mine})
        for ax, (key, label) in zip(axes, keys):
            stats_ = [ci95([r[key] for r in mine if r["timesteps"] == s]) for s in steps]
            mean, half = np.array([m for m, _ in stats_]), np.array([h for _, h in stats_])
            ax.plot(steps, mean, label=f"{name} ({n_seeds} seeds)")
            low, high = mean - half, mean + half
            if key.endswith("_success"):  # a rate: the t-interval of 3 seeds can overshoot [0, 1]
                low, high = np.clip(low, 0, 1), np.clip(high, 0, 1)
            ax.fill_between(steps, low, high, alpha=0.2)
            ax.set_ylabel(label)
    for ax in axes:
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{title} (mean ± 95% CI over seeds)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="sb3_hier/PointUMaze-v0")
    parser.add_argument("--env-kwargs", type=json.loads, default={}, help="JSON kwargs of gym.make, e.g. '{\"horizon\": 50}'")
    parser.add_argument("--variants", nargs="+", default=["sac", "hsac"])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--timesteps", type=int, default=50_000)
    parser.add_argument("--eval-freq", type=int, default=2_500)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--learning-starts", type=int, default=1_000)
    parser.add_argument("--net-arch", type=int, nargs="+", default=[256, 256])
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument(
        "--checkpoint-dir",
        type=Path,
        default=None,
        help="where each run's model zip and replay buffer go (default: OUT/runs, next to its log)",
    )
    parser.add_argument(
        "--keep-buffers",
        action="store_true",
        help="keep a finished run's replay buffer next to its zip, so a later call with a larger --timesteps continues "
        "it (the buffer keeps the size it was made with, the first --timesteps) instead of starting again",
    )
    parser.add_argument("--summarise-only", action="store_true", help="rebuild summary and plot from OUT/runs")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    variants = [parse_variant(v) for v in args.variants]
    config = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()}
    if not args.summarise_only:
        runs = [(name, algo, kw, seed) for seed in args.seeds for name, algo, kw in variants]
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            futures = [pool.submit(run_one, name, algo, kw, seed, config) for name, algo, kw, seed in runs]
            for future in futures:
                future.result()
    names = [name for name, _, _ in variants]
    rows = []
    for name in names:
        for seed in args.seeds:
            log = args.out / "runs" / f"{name}_{seed}.jsonl"
            if log.exists():
                rows.extend(json.loads(line) for line in log.read_text().splitlines())
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    summary = {
        "config": config,
        "variants": {n: {"algo": a, "kwargs": k} for n, a, k in variants},
        "commit": commit,
        "results": summarise(rows),
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    (args.out / "summary.md").write_text(markdown_table(summary["results"]))
    env_text = args.env + (f" {json.dumps(args.env_kwargs)}" if args.env_kwargs else "")
    plot(rows, args.out / "curves.png", f"{env_text}, nets {args.net_arch}")
    print(json.dumps(summary["results"], indent=2))


if __name__ == "__main__":
    main()
