"""``sb3-hier package``: a run folder as a Hugging Face Hub model folder, built fully offline.

The folder holds ``model.zip``, ``config.json`` (algorithm, env, env kwargs, hyperparameters, versions),
``results.json`` (success rate and return per force level), ``README.md`` (a model card whose metadata carries the
metrics, built with ``huggingface_hub.ModelCard``) and, with ``video=True`` and a working renderer, ``replay.mp4``.
Upload it where there is network with ``hf upload <user>/<repo> <folder> .`` (after ``hf auth login``); load it
with :func:`load_packaged` (or ``HierarchicalSAC.load(folder / "model.zip")``).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_hier.common.extras import require
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.common import CONFIG_FILE, MODEL_FILE, env_slug, read_run
from sb3_hier.experiments.robustness import evaluate_runs

with require("zoo", feature=__name__):
    import yaml

PANDA_FORCES = (0.0, 5.0, 10.0, 15.0)


def default_forces(env_id: str) -> tuple[float, ...]:
    """The seed's force levels for robosuite envs, only 0 N for the others (no simulator to push)."""
    return PANDA_FORCES if env_id.startswith("sb3_hier/Panda") else (0.0,)


def _model_card(config: dict[str, Any], results: dict[str, Any], repo_id: str | None) -> str:
    with require("zoo", feature="the model card"):
        from huggingface_hub import EvalResult, ModelCard, ModelCardData

    env, algo = config["env"], config["algo"]
    evals = [
        EvalResult(
            task_type="reinforcement-learning",
            task_name="reinforcement-learning",
            dataset_type=env,
            dataset_name=env,
            metric_type="success_rate",
            metric_name=f"success rate ({force} N)",
            metric_value=round(float(r["success_rate"]), 4),
        )
        for force, r in results["per_force"].items()
    ]
    zero = results["per_force"].get("0.0")
    if zero is not None:
        evals.append(
            EvalResult(
                task_type="reinforcement-learning",
                task_name="reinforcement-learning",
                dataset_type=env,
                dataset_name=env,
                metric_type="mean_reward",
                metric_name="mean return (0 N)",
                metric_value=round(float(zero["mean_return"]), 4),
            )
        )
    name = f"{algo}-{env_slug(env)}"
    data = ModelCardData(
        library_name="stable-baselines3",
        model_name=name,
        tags=["reinforcement-learning", "stable-baselines3", "sb3_hier", "hierarchical-rl", "robosuite", env_slug(env)],
        eval_results=evals,
        license="mit",
    )
    cls_name = cfg.ALGOS[algo].__name__
    table = "\n".join(
        f"| {force} | {100 * r['success_rate']:.1f} | {r['mean_return']:.2f} |" for force, r in results["per_force"].items()
    )
    where = repo_id or "<user>/<repo>"
    body = f"""
# {cls_name} on {env}

A **{cls_name}** agent (sb3_hier, Stable-Baselines3) trained for {config["num_timesteps"]} env steps on `{env}`
(seed {config["seed"]}, env kwargs `{config["env_kwargs"]}`).

## Evaluation

{results["episodes"]} deterministic episodes per force level (ForceDisturbance on the hand), episode seeds
{results["seed"]}…{results["seed"] + results["episodes"] - 1}.

| force (N) | success % | mean return |
|---:|---:|---:|
{table}

## Usage

```python
from sb3_hier.experiments.package import load_packaged, download

folder = download("{where}")                  # or a local folder made by `sb3-hier package`
model = load_packaged(folder)                 # == sb3_hier.{cls_name}.load(folder + "/model.zip")
```

Reproduce: `{config.get("command", "").strip()}`

Hyperparameters: see `config.json` (rl-zoo3 format in sb3_hier's `zoo_configs/{algo}.yml`).
"""
    content = f"---\n{data.to_yaml()}\n---\n{body}"
    return str(ModelCard(content))


def record_video(model: BaseAlgorithm, env_id: str, env_kwargs: dict[str, Any], path: Path, seed: int = 0,
                 max_steps: int = 500, fps: int = 20) -> Path:  # fmt: skip
    """Render one deterministic episode to an mp4 (needs ``imageio[ffmpeg]`` and an offscreen renderer).

    :raises RuntimeError: when rendering or encoding is not possible here.
    """
    import gymnasium as gym
    import numpy as np

    try:
        import imageio.v2 as imageio
    except ImportError as e:
        raise RuntimeError("video needs imageio (pip install 'imageio[ffmpeg]')") from e
    try:
        env = gym.make(env_id, **{**env_kwargs, "render_mode": "rgb_array"})
    except Exception as e:
        raise RuntimeError(f"no renderer for {env_id}: {e}") from e
    frames: list[Any] = []
    try:
        obs, _ = env.reset(seed=seed)
        state, start = None, np.array([True])
        for _ in range(max_steps):
            action, state = model.predict(obs, state=state, episode_start=start, deterministic=True)
            obs, _, terminated, truncated, _ = env.step(action)
            start = np.array([False])
            frames.append(env.render())
            if terminated or truncated:
                break
    finally:
        env.close()
    try:
        imageio.mimsave(path, frames, fps=fps)
    except Exception as e:
        raise RuntimeError(f"cannot encode {path.name}: {e}") from e
    return path


def package(
    run_dir: str | Path,
    out: str | Path,
    forces: Sequence[float] | None = None,
    episodes: int = 10,
    seed: int = 10_000,
    video: bool = False,
    repo_id: str | None = None,
) -> dict[str, Any]:
    """Build the Hub folder ``out`` from the run folder ``run_dir`` (offline).

    :param run_dir: a finished ``train`` folder.
    :param out: folder to write (created; existing files are overwritten).
    :param forces: force levels for ``results.json`` (default: 0/5/10/15 N on Panda envs, 0 N otherwise).
    :param episodes: evaluation episodes per force.
    :param seed: seed of the first evaluation episode.
    :param video: also write ``replay.mp4`` if a renderer is available (skipped with a note otherwise).
    :param repo_id: the Hub repo the card's usage snippet names.
    :return: ``config``, ``results`` and ``files``.
    """
    run_dir, out = Path(run_dir), Path(out)
    meta = read_run(run_dir)
    if meta.get("status") != "finished":
        raise ValueError(f"run_dir={str(run_dir)!r}: status {meta.get('status')!r}, expected a finished run")
    resolved = yaml.safe_load((run_dir / CONFIG_FILE).read_text()) if (run_dir / CONFIG_FILE).is_file() else {}
    forces = tuple(forces) if forces is not None else default_forces(meta["env"])
    rows = evaluate_runs([run_dir], forces=forces, episodes=episodes, seed=seed)
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(run_dir / MODEL_FILE, out / MODEL_FILE)
    command = (run_dir / "command.txt").read_text().strip().splitlines()[-1] if (run_dir / "command.txt").is_file() else ""
    config = {
        "algo": meta["algo"],
        "algo_class": f"{cfg.ALGOS[meta['algo']].__module__}.{cfg.ALGOS[meta['algo']].__name__}",
        "env": meta["env"],
        "env_kwargs": resolved.get("env_kwargs", {}),
        "seed": meta["seed"],
        "num_timesteps": meta.get("num_timesteps"),
        "hyperparams": resolved.get("hyperparams", {}),
        "git_commit": meta.get("git_commit"),
        "versions": meta.get("versions", {}),
        "command": command,
    }
    results = {
        "env": meta["env"],
        "episodes": episodes,
        "seed": seed,
        "deterministic": True,
        "per_force": {str(float(r["force"])): {k: r[k] for k in ("success_rate", "mean_return", "mean_length")} for r in rows},
    }
    (out / "config.json").write_text(json.dumps(config, indent=2))
    (out / "results.json").write_text(json.dumps(results, indent=2))
    (out / "README.md").write_text(_model_card(config, results, repo_id))
    files = [out / MODEL_FILE, out / "config.json", out / "results.json", out / "README.md"]
    if video:
        try:
            model = load_packaged(out)
            files.append(record_video(model, meta["env"], config["env_kwargs"], out / "replay.mp4", seed=seed))
        except RuntimeError as e:
            print(f"no replay video: {e}")
    return {"config": config, "results": results, "files": files}


def load_packaged(folder: str | Path, env: Any = None, device: str = "auto") -> BaseAlgorithm:
    """Load the model of a folder written by :func:`package` (or downloaded from the Hub).

    :param folder: the folder.
    :param env: optional env to attach (as ``Algorithm.load(..., env=env)``).
    :param device: torch device.
    """
    folder = Path(folder)
    config = json.loads((folder / "config.json").read_text())
    return cfg.check_algo(config["algo"]).load(folder / MODEL_FILE, env=env, device=device)


def download(repo_id: str, local_dir: str | Path | None = None) -> str:
    """Fetch a packaged model folder from the Hub (needs network) and return its local path."""
    with require("zoo", feature="download()"):
        from huggingface_hub import snapshot_download

    return str(snapshot_download(repo_id=repo_id, local_dir=None if local_dir is None else str(local_dir)))
