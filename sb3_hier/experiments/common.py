"""Pieces shared by the experiment verbs: run folders, env construction with perturbations, statistics."""

from __future__ import annotations

import json
import math
import os
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from sb3_hier.common.extras import require

#: files of a run folder written by ``train``
MODEL_FILE = "model.zip"
RUN_FILE = "run.json"
CONFIG_FILE = "config.yml"
COMMAND_FILE = "command.txt"
EVAL_FILE = "evaluations.csv"
CHECKPOINT_DIR = "checkpoint"
TB_DIR = "tb"


def env_slug(env_id: str) -> str:
    """File-system name of an env id (``sb3_hier/PandaReach-v0`` -> ``sb3_hier-PandaReach-v0``, as rl-zoo3 names it)."""
    return env_id.replace("/", "-")


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temp file in the same folder and a rename, so that a process killed
    mid-write (a session ending, a cluster pre-empting) leaves the old file or the new one, never half of one.

    :param path: the file.
    :param text: its new content.
    :return: the path.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def read_run(run_dir: str | Path) -> dict[str, Any]:
    """The ``run.json`` of a run folder.

    :param run_dir: a folder written by ``train``.
    :raises FileNotFoundError: when it holds no ``run.json``.
    """
    path = Path(run_dir) / RUN_FILE
    if not path.is_file():
        raise FileNotFoundError(f"run_dir={str(run_dir)!r}: no {RUN_FILE} (not a folder written by `sb3-hier train`)")
    return json.loads(path.read_text())


def find_runs(paths: Sequence[str | Path], need_model: bool = True) -> list[Path]:
    """Run folders (holding ``run.json`` and ``model.zip``) at or below ``paths``, sorted.

    :param paths: run folders or roots of sweeps.
    :param need_model: only folders with a ``model.zip`` (``False`` for what reads only the logs, e.g. the curves of
        committed results, which keep no model binaries).
    :raises FileNotFoundError: when a path does not exist or nothing is found.
    """
    found: set[Path] = set()
    for p in map(Path, paths):
        if not p.exists():
            raise FileNotFoundError(f"{str(p)!r}: no such run folder or sweep root")
        candidates = [p] if (p / RUN_FILE).is_file() else [f.parent for f in p.rglob(RUN_FILE)]
        found.update(c for c in candidates if c.name != CHECKPOINT_DIR and (not need_model or (c / MODEL_FILE).is_file()))
    if not found:
        wanted = "run.json + model.zip" if need_model else "run.json"
        raise FileNotFoundError(f"no finished runs ({wanted}) under {[str(p) for p in paths]}")
    return sorted(found)


def git_commit(path: str | Path | None = None) -> str | None:
    """The commit of the checkout holding ``path`` (default: this package), or None outside git."""
    where = Path(path) if path is not None else Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def git_dirty(path: str | Path | None = None) -> bool | None:
    """True when the checkout holding ``path`` (default: this package) has uncommitted changes under ``sb3_hier/``."""
    where = Path(path) if path is not None else Path(__file__).resolve().parents[1]
    cmd = ["git", "status", "--porcelain", "--", "."]
    try:
        out = subprocess.run(cmd, cwd=where, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return bool(out.stdout.strip()) if out.returncode == 0 else None


def make_env(
    env_id: str,
    env_kwargs: dict[str, Any] | None = None,
    force: float = 0.0,
    noise: float = 0.0,
    friction: Sequence[float] | None = None,
    force_kwargs: dict[str, Any] | None = None,
) -> gym.Env:
    """``gym.make(env_id, **env_kwargs)`` with the seed's perturbations on top.

    :param env_id: registered id.
    :param env_kwargs: constructor kwargs.
    :param force: :class:`~sb3_hier.envs.wrappers.ForceDisturbance` magnitude in N (0: no wrapper).
    :param noise: :class:`~sb3_hier.envs.wrappers.SensorNoise` std on every observation entry (0: no wrapper).
    :param friction: ``(low, high)`` scale range of :class:`~sb3_hier.envs.wrappers.FrictionRandomization`, or None.
    :param force_kwargs: extra ForceDisturbance kwargs (``probability``, ``duration``, ``interval``).
    :raises ValueError: on a negative force/noise or a malformed friction range.
    """
    from sb3_hier.envs.wrappers import ForceDisturbance, FrictionRandomization, SensorNoise

    if force < 0:
        raise ValueError(f"--force {force}: must be >= 0 N")
    if noise < 0:
        raise ValueError(f"--noise {noise}: must be >= 0")
    env = gym.make(env_id, **(env_kwargs or {}))
    try:
        if friction is not None:
            if len(friction) != 2 or not 0 <= friction[0] <= friction[1]:
                raise ValueError(f"--friction {list(friction)}: expected LOW HIGH with 0 <= LOW <= HIGH")
            env = FrictionRandomization(env, scale_range=(float(friction[0]), float(friction[1])))
        if force > 0:
            env = ForceDisturbance(env, magnitude=float(force), **(force_kwargs or {}))
        if noise > 0:
            env = SensorNoise(env, float(noise))
    except TypeError as e:
        env.close()
        raise ValueError(f"perturbations on {env_id!r}: {e}") from e
    except Exception:
        env.close()
        raise
    return env


def mean_ci(values: Sequence[float] | np.ndarray, confidence: float = 0.95) -> tuple[float, float]:
    """Mean and half-width of the Student-t confidence interval of the mean (0 for a single value).

    :param values: one number per seed.
    :param confidence: confidence level.
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan, math.nan
    if x.size == 1:
        return float(x[0]), 0.0
    with require("zoo", feature="mean_ci (confidence intervals)"):
        from scipy import stats

    half = float(stats.t.ppf(0.5 + confidence / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))
    return float(x.mean()), half
