"""``sb3-hier evaluate``: success rate and return of a checkpoint, optionally under the seed's perturbations."""

from __future__ import annotations

import csv
import json
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.save_util import json_to_data

from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.common.extras import require
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.common import CONFIG_FILE, MODEL_FILE, RUN_FILE, make_env

with require("zoo", feature=__name__):
    import yaml

#: how a hierarchical model's manager acts during an evaluation: as trained, or holding its first sub-goal
MANAGERS = ("replan", "frozen")
#: action modes, the first the default; ``stochastic`` samples at both levels, ``stochastic-worker`` only the worker's
#: actions under the manager's deterministic sub-goals (a hierarchy's compliance without sampled sub-goals; a flat
#: policy has no manager, so for it the mode is ``stochastic``)
ACTION_MODES = ("deterministic", "stochastic", "stochastic-worker")
RESULT_COLUMNS = ["force", "noise", "friction", "deterministic", "success_rate", "final_success_rate", "mean_return",
                  "mean_length", "episodes", "mode"]  # fmt: skip


def action_flags(mode: str) -> tuple[bool, bool | None]:
    """``(deterministic, manager_deterministic)`` of an action mode, as
    :func:`~sb3_hier.common.evaluation.evaluate_success` takes them (None: the manager follows ``deterministic``).

    :raises ValueError: on a mode not in :data:`ACTION_MODES`.
    """
    flags = {"deterministic": (True, None), "stochastic": (False, None), "stochastic-worker": (False, True)}
    if mode not in flags:
        raise ValueError(f"mode={mode!r}: expected one of {', '.join(ACTION_MODES)}")
    return flags[mode]


def action_mode(deterministic: bool, manager_deterministic: bool | None = None) -> str:
    """The name of a pair of action flags, the inverse of :func:`action_flags`; a deterministic worker under sampled
    sub-goals (no action mode of the sweeps) is ``stochastic-manager``, as ``sb3-hier plot-subgoals --mode`` names it."""
    if manager_deterministic is None or manager_deterministic == deterministic:
        return ACTION_MODES[0] if deterministic else ACTION_MODES[1]
    return "stochastic-manager" if deterministic else ACTION_MODES[2]


def run_info(path: str | Path) -> dict[str, Any]:
    """``algo``, ``env``, ``seed``, ``env_kwargs`` and ``model`` path of a run folder, or of a zip inside one.

    :param path: a run folder or a model zip.
    :return: what is known (``algo``/``env`` are None for a bare zip).
    :raises FileNotFoundError: when there is no model.
    """
    path = Path(path)
    run_dir, model = (path, path / MODEL_FILE) if path.is_dir() else (path.parent, path)
    if not model.is_file():
        raise FileNotFoundError(f"{str(path)!r}: no model zip ({MODEL_FILE}) found")
    info: dict[str, Any] = {"algo": None, "env": None, "seed": None, "env_kwargs": {}, "model": model, "run_dir": None}
    if (run_dir / RUN_FILE).is_file():
        run = json.loads((run_dir / RUN_FILE).read_text())
        info.update(algo=run.get("algo"), env=run.get("env"), seed=run.get("seed"), run_dir=run_dir)
        if (run_dir / CONFIG_FILE).is_file():
            info["env_kwargs"] = dict(yaml.safe_load((run_dir / CONFIG_FILE).read_text()).get("env_kwargs") or {})
    return info


def _uses_her_buffer(model_zip: Path) -> bool:
    """Whether a saved model was trained with SB3's ``HerReplayBuffer`` (SB3 then loads it only with an env)."""
    with zipfile.ZipFile(model_zip) as archive:  # the data entry only: the weights are loaded once, by load()
        data = json_to_data(archive.read("data").decode()) if "data" in archive.namelist() else {}
    buffer_class = data.get("replay_buffer_class")
    return isinstance(buffer_class, type) and issubclass(buffer_class, HerReplayBuffer)


def load_model(path: str | Path, algo: str | None = None, device: str = "auto") -> tuple[BaseAlgorithm, dict[str, Any]]:
    """Load the model of a run folder (or a zip; ``algo`` needed outside a run folder).

    A model trained with SB3's ``HerReplayBuffer`` (flat SAC on a GoalEnv) is loaded with its run's env, which SB3
    requires for that buffer.

    :param path: run folder or model zip.
    :param algo: algorithm name (overrides the run's).
    :param device: torch device.
    :return: ``(model, run_info)``.
    :raises ConfigError: when the algorithm is unknown or cannot be found out, or a ``HerReplayBuffer`` model is
        outside a run folder (its env is unknown).
    """
    info = run_info(path)
    name = algo or info["algo"]
    if name is None:
        raise cfg.ConfigError(f"{str(path)!r} is not in a run folder: pass --algo ({', '.join(sorted(cfg.ALGOS))})")
    info["algo"] = name
    env = None
    if _uses_her_buffer(info["model"]):
        if info["env"] is None:
            raise cfg.ConfigError(
                f"{str(path)!r} was trained with HerReplayBuffer, which SB3 loads only with its env, and it is not in a "
                "run folder that names the env: load it in Python with <Algo>.load(path, env=...)"
            )
        env = make_env(info["env"], info["env_kwargs"])
    return cfg.check_algo(name).load(info["model"], env=env, device=device), info


def _checked_model(
    path: str | Path, algo: str | None, episodes: int, model: BaseAlgorithm | None
) -> tuple[BaseAlgorithm, dict[str, Any]]:
    """The model to evaluate (loaded unless given) and its run info, after checking ``episodes``."""
    if episodes < 1:
        raise cfg.ConfigError(f"--episodes {episodes}: must be >= 1")
    if model is None:
        return load_model(path, algo)
    return model, run_info(path)


def evaluate(
    path: str | Path,
    env: str | None = None,
    algo: str | None = None,
    episodes: int = 10,
    forces: Sequence[float] = (0.0,),
    noise: float = 0.0,
    friction: Sequence[float] | None = None,
    deterministic: bool = True,
    seed: int = 10_000,
    env_kwargs: dict[str, Any] | None = None,
    force_kwargs: dict[str, Any] | None = None,
    model: BaseAlgorithm | None = None,
    manager: str = "replan",
    manager_deterministic: bool | None = None,
) -> list[dict[str, Any]]:
    """Evaluate a checkpoint at every force level (same seeded episodes at each level).

    :param path: run folder or model zip.
    :param env: env id (default: the run's).
    :param algo: algorithm (default: the run's).
    :param episodes: episodes per force level.
    :param forces: ForceDisturbance magnitudes in N (0 = unperturbed).
    :param noise: SensorNoise std on all observation entries (0: none).
    :param friction: FrictionRandomization ``(low, high)`` or None.
    :param deterministic: deterministic actions (False: sample).
    :param seed: seed of the first episode.
    :param env_kwargs: env kwargs merged over the run's.
    :param force_kwargs: extra ForceDisturbance kwargs (``body="object"`` pushes the task's object).
    :param model: an already loaded model (skips loading).
    :param manager: hierarchical models: ``"replan"`` (the manager decides every ``manager_period`` steps, the policy
        as trained) or ``"frozen"`` (the manager decides once, at the episode start, and the worker pursues that target
        s_0 + g_0 to the end: the ``"held"`` mode of :func:`~sb3_hier.common.ablation.manager_ablation`).
    :param manager_deterministic: hierarchical models: the manager's mode where it differs from ``deterministic``
        (``deterministic=False, manager_deterministic=True``: a sampling worker under deterministic sub-goals).
    :return: one row per force level (``RESULT_COLUMNS``).
    :raises ConfigError: on an unknown env id or algorithm, when the env is unknown for a bare zip, or for
        ``manager="frozen"`` on a flat model.
    :raises ValueError: on a ``manager`` other than ``"replan"`` or ``"frozen"``.
    :raises TypeError: for ``manager_deterministic`` on a flat model, which has no manager.
    """
    if manager not in MANAGERS:
        raise ValueError(f"manager={manager!r}: expected one of {', '.join(MANAGERS)}")
    model, info = _checked_model(path, algo, episodes, model)
    env_id = env or info["env"]
    if env_id is None:
        ids = ", ".join(cfg.registered_env_ids())
        raise cfg.ConfigError(f"{str(path)!r} is not in a run folder: pass --env (one of {ids})")
    cfg.check_env_id(env_id)
    kwargs = {**info["env_kwargs"], **(env_kwargs or {})}
    rows = []
    for force in forces:
        e = make_env(env_id, kwargs, force=float(force), noise=noise, friction=friction, force_kwargs=force_kwargs)
        try:
            # a fresh one per level: the frozen goal and the episode count start anew on the same seeded episodes
            actor = model if manager == "replan" else _frozen_manager(model, path, seed)
            res = evaluate_success(actor, e, episodes, seed=seed, deterministic=deterministic,
                                   manager_deterministic=manager_deterministic)  # fmt: skip
        finally:
            e.close()
        rows.append(
            {
                "force": float(force),
                "noise": float(noise),
                "friction": "" if friction is None else f"{friction[0]}-{friction[1]}",
                "deterministic": deterministic,
                "success_rate": res["success_rate"],
                "final_success_rate": res["final_success_rate"],
                "mean_return": res["mean_return"],
                "mean_length": res["mean_length"],
                "episodes": episodes,
                "mode": action_mode(deterministic, manager_deterministic),
            }
        )
    return rows


def _frozen_manager(model: BaseAlgorithm, path: str | Path, seed: int) -> Any:
    """``model`` acting with the episode's first target held (:class:`~sb3_hier.common.ablation.AblatedManager`, mode
    ``"held"``)."""
    from sb3_hier.common.ablation import AblatedManager

    try:
        return AblatedManager(model, "held", seed=seed)
    except TypeError:
        raise cfg.ConfigError(
            f"manager='frozen': {str(path)!r} holds a {type(model).__name__} model, which has no manager to freeze; it "
            "needs a hierarchical run (hsac or hddpg)"
        ) from None


def write_rows(rows: list[dict[str, Any]], path: str | Path, columns: Sequence[str] | None = None) -> Path:
    """Write rows as CSV (``.csv``) or JSON (anything else).

    :param rows: dicts with the same keys.
    :param path: output file.
    :param columns: column order (default: the keys of the first row).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".csv":
        with open(path, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(columns or rows[0].keys()), extrasaction="ignore")
            writer.writeheader()
            writer.writerows(rows)
    else:
        path.write_text(json.dumps(rows, indent=2))
    return path


def format_rows(rows: list[dict[str, Any]]) -> str:
    """A small text table of evaluation rows."""
    lines = [f"{'force (N)':>9}  {'success':>7}  {'at end':>7}  {'return':>9}  {'length':>7}"]
    for r in rows:
        final = r.get("final_success_rate", float("nan"))
        lines.append(f"{r['force']:>9.1f}  {r['success_rate']:>7.2f}  {final:>7.2f}  {r['mean_return']:>9.2f}  "
                     f"{r['mean_length']:>7.1f}")  # fmt: skip
    return "\n".join(lines)


# ---- manager ablation: ``sb3-hier evaluate RUN --manager-ablation`` (sb3_hier.common.ablation) -----------------------

#: columns of ``manager_ablation.csv``, one row per mode of :func:`sb3_hier.common.ablation.manager_ablation`
ABLATION_COLUMNS = [
    "mode",
    "success_rate",
    "mean_return",
    "subgoal_attainment",
    "subgoal_remaining",
    "tolerance",
    "episodes",
    "deterministic",
]

#: the file ``--out`` gets inside a folder
ABLATION_FILE = "manager_ablation.csv"


def ablation_out_path(out: str | Path) -> Path:
    """Where ``--manager-ablation --out OUT`` writes: ``OUT`` itself for a ``.csv``/``.json`` file, else ``OUT/``
    :data:`ABLATION_FILE`.

    :param out: the ``--out`` argument.
    """
    out = Path(out)
    return out if out.suffix in (".csv", ".json") else out / ABLATION_FILE


def evaluate_manager_ablation(
    path: str | Path,
    env: str | None = None,
    algo: str | None = None,
    episodes: int = 50,
    deterministic: bool = True,
    seed: int = 10_000,
    env_kwargs: dict[str, Any] | None = None,
    tolerance: float | None = None,
    model: BaseAlgorithm | None = None,
) -> list[dict[str, Any]]:
    """:func:`~sb3_hier.common.ablation.manager_ablation` of a checkpoint on its run's env (and env kwargs).

    :param path: run folder or model zip.
    :param env: env id (default: the run's).
    :param algo: algorithm (default: the run's).
    :param episodes: episodes per mode (episode k: ``seed + k``, the same in every mode).
    :param deterministic: deterministic actions (False: sample).
    :param seed: seed of the first episode.
    :param env_kwargs: env kwargs merged over the run's.
    :param tolerance: sub-goal tolerance ε (default: the model's ``subgoal_tolerance()``).
    :param model: an already loaded model (skips loading).
    :return: one row per mode (keys include :data:`ABLATION_COLUMNS`).
    :raises ConfigError: for a flat model (no manager), ``episodes < 1``, an unknown env id or algorithm.
    """
    from sb3_hier.common.ablation import manager_ablation
    from sb3_hier.common.policies import HierarchicalPolicy

    model, info = _checked_model(path, algo, episodes, model)
    if not isinstance(getattr(model, "policy", None), HierarchicalPolicy):
        raise cfg.ConfigError(
            f"--manager-ablation: {str(path)!r} holds a {type(model).__name__} model, which has no manager whose "
            "sub-goals could be ablated; it needs a hierarchical run (hsac or hddpg)"
        )
    env_id = env or info["env"]
    if env_id is None:
        ids = ", ".join(cfg.registered_env_ids())
        raise cfg.ConfigError(f"{str(path)!r} is not in a run folder: pass --env (one of {ids})")
    cfg.check_env_id(env_id)
    e = make_env(env_id, {**info["env_kwargs"], **(env_kwargs or {})})
    try:
        return manager_ablation(model, e, episodes, seed=seed, deterministic=deterministic, tolerance=tolerance)
    finally:
        e.close()


# ---- end of the manager ablation -----------------------------------------------------------------------------------

__all__ = [
    "ABLATION_COLUMNS",
    "ABLATION_FILE",
    "ACTION_MODES",
    "MANAGERS",
    "RESULT_COLUMNS",
    "ablation_out_path",
    "action_flags",
    "action_mode",
    "evaluate",
    "evaluate_manager_ablation",
    "format_rows",
    "load_model",
    "run_info",
    "write_rows",
]
