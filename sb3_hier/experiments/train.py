"""``sb3-hier train``: one run of one algorithm on one env and seed, into one folder.

A run folder holds ``model.zip`` (final), ``<k>.monitor.csv`` (SB3 Monitor per env, with ``is_success``),
``evaluations.csv`` (success rate, return and length vs env steps; also ``evaluations.npz`` as SB3's EvalCallback
writes it), ``tb/`` (TensorBoard), ``config.yml`` (the resolved hyperparameters), ``command.txt``, ``run.json``
(status, versions, commit, final evaluation) and ``checkpoint/`` (model + replay buffers, at every evaluation) from
which an interrupted run resumes. Python callers (e.g. a tuner) use :func:`train` directly.
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import sys
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv

from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.common.extras import require
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.common import (
    CHECKPOINT_DIR,
    COMMAND_FILE,
    CONFIG_FILE,
    EVAL_FILE,
    MODEL_FILE,
    RUN_FILE,
    TB_DIR,
    git_commit,
    git_dirty,
    make_env,
    write_text_atomic,
)
from sb3_hier.experiments.demos import DemoSettings, add_to_model
from sb3_hier.experiments.resume import enlarged_replay_buffer

with require("zoo", feature=__name__):
    import tensorboard  # noqa: F401  (SB3 writes each run's TensorBoard log, tb/)
    import yaml

EVAL_COLUMNS = ["timesteps", "success_rate", "mean_return", "mean_length", "episodes", "wall_seconds"]


@dataclass
class TrainResult:
    """What :func:`train` returns.

    :param model: the trained model (still attached to its training env, which is closed).
    :param out: the run folder.
    :param evaluations: one dict per evaluation (the rows of ``evaluations.csv``).
    :param skipped: True when the run was already finished and nothing was trained.
    """

    model: BaseAlgorithm | None
    out: Path
    evaluations: list[dict[str, float]] = field(default_factory=list)
    skipped: bool = False

    @property
    def final(self) -> dict[str, float] | None:
        """The last evaluation, or None."""
        return self.evaluations[-1] if self.evaluations else None


def read_evaluations(path: str | Path) -> list[dict[str, float]]:
    """Rows of an ``evaluations.csv`` (empty when the file is missing)."""
    path = Path(path)
    if not path.is_file():
        return []
    lines = path.read_text().strip().splitlines()
    if len(lines) < 2:
        return []
    header = lines[0].split(",")
    return [dict(zip(header, map(float, line.split(",")))) for line in lines[1:]]


def _write_evaluations(path: Path, rows: list[dict[str, float]]) -> None:
    # optional columns (e.g. success_rate_stochastic_manager of hierarchical models) follow the fixed ones
    extra = sorted({k for r in rows for k in r} - set(EVAL_COLUMNS))
    columns = [*EVAL_COLUMNS, *extra]
    body = "".join(",".join(repr(float(r.get(c, float("nan")))) for c in columns) + "\n" for r in rows)
    text = ",".join(columns) + "\n" + body
    write_text_atomic(path, text)
    npz = {
        "timesteps": np.array([int(r["timesteps"]) for r in rows]),
        "results": np.array([[r["mean_return"]] for r in rows]),
        "ep_lengths": np.array([[r["mean_length"]] for r in rows]),
        "successes": np.array([[r["success_rate"]] for r in rows]),
    }
    np.savez(path.with_suffix(".npz"), **npz)  # type: ignore[arg-type]


class SuccessEvalCallback(BaseCallback):
    """Every ``eval_freq`` env steps: evaluate success and return, append to ``evaluations.csv``, checkpoint.

    Evaluation uses :func:`~sb3_hier.common.evaluation.evaluate_success` on a separate env (the same seeded
    episodes each time), so hierarchical models keep their goals in the ``predict`` state and training goals are
    untouched. The checkpoint (model + replay buffers) is written after the row, so a resumed run never repeats or
    loses an evaluation.

    :param env_fn: builds the evaluation env.
    :param out: run folder.
    :param eval_freq: env steps between evaluations (counted over all envs).
    :param n_episodes: episodes per evaluation.
    :param seed: seed of the first evaluation episode.
    :param deterministic: deterministic actions.
    :param stochastic: also evaluate with sampled actions (column ``success_rate_stochastic``).
    :param checkpoint: write ``checkpoint/`` after each evaluation.
    :param rows: evaluations so far (when resuming).
    :param on_evaluation: called with each new row (e.g. a tuner's pruning hook; it may raise to stop).
    """

    def __init__(
        self,
        env_fn: Callable[[], gym.Env],
        out: Path,
        eval_freq: int,
        n_episodes: int,
        seed: int,
        deterministic: bool = True,
        stochastic: bool = True,
        checkpoint: bool = True,
        rows: list[dict[str, float]] | None = None,
        on_evaluation: Callable[[dict[str, float]], None] | None = None,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        self.env_fn = env_fn
        self.out = out
        self.eval_freq = eval_freq
        self.n_episodes = n_episodes
        self.seed = seed
        self.deterministic = deterministic
        self.stochastic = stochastic
        self.checkpoint = checkpoint
        self.rows = list(rows or [])
        self.on_evaluation = on_evaluation
        self._env: gym.Env | None = None
        self._last = int(self.rows[-1]["timesteps"]) if self.rows else 0
        self._start = time.perf_counter() - (self.rows[-1]["wall_seconds"] if self.rows else 0.0)

    def _on_step(self) -> bool:
        # The last step is evaluated after learn() returns, on the model that gets saved (SB3 still takes the
        # gradient steps of that step after the callback).
        final = self.num_timesteps >= getattr(self.model, "_total_timesteps", float("inf"))
        if self.eval_freq > 0 and self.num_timesteps - self._last >= self.eval_freq and not final:
            self.evaluate()
        return True

    def evaluate(self) -> dict[str, float]:
        """Evaluate now, record the row, checkpoint."""
        self._last = self.num_timesteps
        if self._env is None:
            self._env = self.env_fn()
        res = evaluate_success(self.model, self._env, self.n_episodes, seed=self.seed, deterministic=self.deterministic)
        row = {
            "timesteps": float(self.num_timesteps),
            "success_rate": res["success_rate"],
            "mean_return": res["mean_return"],
            "mean_length": res["mean_length"],
            "episodes": float(self.n_episodes),
            "wall_seconds": round(time.perf_counter() - self._start, 2),
        }
        if self.stochastic and self.deterministic:
            # what the policy does while it trains (sampled actions at both levels), beside what users ship
            sampled = evaluate_success(self.model, self._env, self.n_episodes, seed=self.seed, deterministic=False)
            row["success_rate_stochastic"] = sampled["success_rate"]
        if hasattr(getattr(self.model, "policy", None), "manager"):
            # the manager's mode alone: sampled sub-goals, deterministic worker (training succeeding while the
            # deterministic evaluation fails points at the manager's mean goal)
            sampled = evaluate_success(self.model, self._env, self.n_episodes, seed=self.seed, manager_deterministic=False)
            row["success_rate_stochastic_manager"] = sampled["success_rate"]
        self.rows = [r for r in self.rows if r["timesteps"] < row["timesteps"]] + [row]
        _write_evaluations(self.out / EVAL_FILE, self.rows)
        if getattr(self.model, "_logger", None) is not None:
            self.logger.record("eval/success_rate", row["success_rate"])
            self.logger.record("eval/mean_reward", row["mean_return"])
            self.logger.record("eval/mean_ep_length", row["mean_length"])
            for key in ("success_rate_stochastic", "success_rate_stochastic_manager"):
                if key in row:
                    self.logger.record(f"eval/{key}", row[key])
            self.logger.dump(self.num_timesteps)
        if self.verbose:
            print(f"eval @ {self.num_timesteps}: success {row['success_rate']:.2f}, return {row['mean_return']:.2f}")
        if self.checkpoint:
            save_checkpoint(self.model, self.out)
        if self.on_evaluation is not None:
            self.on_evaluation(row)
        return row

    def close(self) -> None:
        """Close the evaluation env."""
        if self._env is not None:
            self._env.close()
            self._env = None


def save_checkpoint(model: BaseAlgorithm, out: Path) -> None:
    """Write ``out/checkpoint/`` (model zip, replay buffers, step count) atomically enough to resume from."""
    ckpt = out / CHECKPOINT_DIR
    ckpt.mkdir(parents=True, exist_ok=True)
    model.save(ckpt / "model.tmp.zip")
    model.save_replay_buffer(ckpt / "replay_buffer.tmp.pkl")  # type: ignore[attr-defined]
    os.replace(ckpt / "model.tmp.zip", ckpt / MODEL_FILE)
    os.replace(ckpt / "replay_buffer.tmp.pkl", ckpt / "replay_buffer.pkl")
    write_text_atomic(ckpt / "state.json", json.dumps({"num_timesteps": int(model.num_timesteps)}))


#: settings a resumed run may change, as (level dict or None, key): the buffers grow to the new budget
#: (:func:`grow_resumed_buffers`)
RESUMABLE_CHANGES = ((None, "buffer_size"), ("manager_kwargs", "buffer_size"))


def _without_resumable(hyperparams: Mapping[str, Any] | None) -> dict[str, Any]:
    """``hyperparams`` without the settings a resumed run may change (:data:`RESUMABLE_CHANGES`)."""
    out = dict(hyperparams or {})
    for group, key in RESUMABLE_CHANGES:
        if group is None:
            out.pop(key, None)
        elif isinstance(out.get(group), Mapping):
            out[group] = {k: v for k, v in out[group].items() if k != key}
    return out


def check_resumed_settings(previous: Mapping[str, Any], resolved: Mapping[str, Any], out: Path) -> None:
    """Refuse to resume a run with other settings than those its checkpoint was trained with.

    The checkpoint's model keeps its own hyperparameters (SB3's ``load``), so a changed ``--hparam``, config file or
    ``--env-kwargs`` would silently not apply while ``config.yml`` claimed it did.

    :param previous: the run folder's ``config.yml`` (the settings of the segment that wrote the checkpoint).
    :param resolved: the settings this call resolved, in the same form.
    :param out: the run folder (for the message).
    :raises ConfigError: naming every setting that differs, with both values.
    """
    changed = []
    for section in ("policy", "n_envs", "env_kwargs", "hyperparams", "worker_from"):
        old, new = previous.get(section), resolved.get(section)
        if section == "hyperparams":
            old, new = _without_resumable(old), _without_resumable(new)
            keys = sorted(set(old) | set(new))
            unset = "(unset)"
            changed += [f"{k}: {old.get(k, unset)!r} -> {new.get(k, unset)!r}" for k in keys if old.get(k) != new.get(k)]
        elif old is not None and old != new:
            changed.append(f"{section}: {old!r} -> {new!r}")
    if changed:
        raise cfg.ConfigError(
            f"--resume: {out} was trained with other settings, which its checkpoint keeps: {'; '.join(changed)}. "
            "Pass the settings it was started with (its config.yml), train into a new --out, or --no-resume to start over."
        )


def grow_resumed_buffers(model: BaseAlgorithm, model_kwargs: Mapping[str, Any]) -> None:
    """Enlarge a resumed model's replay buffers to this call's ``buffer_size`` / ``manager_kwargs["buffer_size"]``.

    ``train`` caps the buffers at the run's steps; the checkpoint keeps the capacity of the call that started the
    run, so a run resumed with more steps would overwrite its oldest transitions where one uninterrupted run keeps
    them. Buffers never shrink. The SB3 replay buffer is replaced by a larger one that SB3's ``add()`` filled with the
    stored transitions (:func:`sb3_hier.experiments.resume.enlarged_replay_buffer`).

    :param model: the loaded model with its loaded buffers.
    :param model_kwargs: this call's resolved algorithm arguments.
    """
    wanted = int(model_kwargs.get("buffer_size", 0))
    buffer = getattr(model, "replay_buffer", None)
    if buffer is not None and wanted > buffer.buffer_size * buffer.n_envs:
        grown = enlarged_replay_buffer(buffer, wanted)
        if grown is not None:
            model.replay_buffer = grown  # type: ignore[attr-defined]
            model.buffer_size = wanted  # type: ignore[attr-defined]
        else:
            warnings.warn(
                f"buffer_size={wanted}: a {type(buffer).__name__} (not one of SB3's ReplayBuffer/DictReplayBuffer) keeps "
                f"its checkpoint's size {buffer.buffer_size * buffer.n_envs}, so the oldest transitions are overwritten "
                "past it",
                stacklevel=2,
            )
    manager = getattr(model, "manager_buffer", None)
    wanted_manager = int((model_kwargs.get("manager_kwargs") or {}).get("buffer_size", 0))
    if manager is not None and wanted_manager > manager.buffer_size:
        manager.grow(wanted_manager)
        # the saved options say what the buffer now holds, so a later load builds it at this size
        model.manager_kwargs = {**(model.manager_kwargs or {}), "buffer_size": wanted_manager}  # type: ignore[attr-defined]
        model.manager_config.buffer_size = wanted_manager  # type: ignore[attr-defined]


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    if isinstance(value, np.generic):
        return value.item()
    return repr(value)


def _versions() -> dict[str, str]:
    import stable_baselines3
    import torch

    import sb3_hier

    return {
        "python": platform.python_version(),
        "sb3_hier": sb3_hier.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "torch": torch.__version__,
        "gymnasium": gym.__version__,
    }


def _make_vec_env(
    env_id: str, n_envs: int, env_kwargs: dict[str, Any], monitor_kwargs: dict[str, Any], prefix: str, out: Path, vec_env: str
) -> VecEnv:
    kwargs = {"info_keywords": ("is_success",), **monitor_kwargs}
    if "is_success" not in kwargs["info_keywords"]:
        kwargs["info_keywords"] = (*kwargs["info_keywords"], "is_success")

    def thunk(rank: int) -> Callable[[], gym.Env]:
        def _init() -> gym.Env:
            # make_env (a module-level function, pickled by reference), not gym.make: unpickling it imports sb3_hier,
            # which registers the sb3_hier/ ids in a SubprocVecEnv's fresh process too
            return Monitor(make_env(env_id, env_kwargs), filename=str(out / f"{prefix}{rank}"), **kwargs)

        return _init

    fns = [thunk(i) for i in range(n_envs)]
    if vec_env not in ("dummy", "subproc"):
        raise cfg.ConfigError(f"--vec-env {vec_env!r}: valid: dummy, subproc")
    # subproc with one env too: overlap_updates_with_env needs the env in its own process to save any time
    return SubprocVecEnv(fns) if vec_env == "subproc" else DummyVecEnv(fns)


def is_finished(out: str | Path, timesteps: int | None = None) -> bool:
    """True when ``out`` holds a finished run (of at least ``timesteps`` steps when given)."""
    path = Path(out) / RUN_FILE
    if not path.is_file() or not (Path(out) / MODEL_FILE).is_file():
        return False
    run = json.loads(path.read_text())
    return run.get("status") == "finished" and (timesteps is None or int(run.get("num_timesteps", 0)) >= timesteps)


def train(
    algo: str,
    env: str,
    out: str | Path,
    timesteps: int | None = None,
    seed: int = 0,
    n_envs: int | None = None,
    config: str | Path | None = None,
    hparams: dict[str, Any] | Sequence[str] | None = None,
    env_kwargs: dict[str, Any] | None = None,
    eval_freq: int = 10_000,
    eval_episodes: int = 10,
    eval_seed: int = 10_000,
    checkpoint: bool = True,
    resume: bool = True,
    cap_buffers: bool = True,
    progress_bar: bool = False,
    verbose: int = 0,
    threads: int | None = 1,
    vec_env: str = "dummy",
    device: str = "auto",
    callbacks: Sequence[BaseCallback] = (),
    on_evaluation: Callable[[dict[str, float]], None] | None = None,
    command: str | None = None,
) -> TrainResult:
    """Train ``algo`` on ``env`` into the run folder ``out`` (see the module docstring for its files).

    :param algo: ``hsac``, ``hddpg``, ``sac`` or ``ddpg``.
    :param env: registered env id.
    :param out: run folder.
    :param timesteps: env steps (default: the config's ``n_timesteps``).
    :param seed: seed of the model and the training envs.
    :param n_envs: parallel training envs (default: the config's ``n_envs``, else 1).
    :param config: rl-zoo3-format yml (default ``zoo_configs/<algo>.yml``).
    :param hparams: overrides, a dict or ``key=value`` strings (checked against the algorithm's arguments).
    :param env_kwargs: env constructor kwargs, merged over the config's ``env_kwargs``.
    :param eval_freq: env steps between evaluations (<= 0: only the final one).
    :param eval_episodes: episodes per evaluation.
    :param eval_seed: seed of the first evaluation episode (the same episodes for every model).
    :param checkpoint: write ``checkpoint/`` (model + buffers) after each evaluation.
    :param resume: continue from ``out/checkpoint`` when present; skip when the run is already finished.
    :param cap_buffers: cap ``buffer_size``/``manager_buffer_size`` at ``timesteps`` (the ring never wraps either
        way, so learning is identical; it only avoids allocating and checkpointing unused rows). A run resumed with
        more steps grows its checkpoint's buffers to the new cap (:func:`grow_resumed_buffers`).
    :param progress_bar: show SB3's progress bar.
    :param verbose: SB3 verbosity.
    :param threads: torch threads (None: leave torch's setting).
    :param vec_env: ``dummy`` or ``subproc``.
    :param device: torch device.
    :param callbacks: extra SB3 callbacks.
    :param on_evaluation: called with each evaluation row (may raise to stop the run, e.g. Optuna pruning).
    :param command: command line to record (default: ``sys.argv``).
    :return: a :class:`TrainResult`.
    :raises ConfigError: on an unknown algorithm, env id or hyperparameter, or a resume with other settings than the
        checkpoint's (:func:`check_resumed_settings`).
    """
    import torch as th

    cls = cfg.check_algo(algo)
    cfg.check_env_id(env)
    out = Path(out)
    if threads:
        th.set_num_threads(threads)
    if isinstance(hparams, Mapping):
        overrides = dict(hparams)
    else:
        overrides = cfg.parse_overrides(hparams or (), algo)
    cfg.check_keys(algo, overrides, source="hparams")
    raw = cfg.merge_overrides(cfg.load_config(algo, env, config), overrides)
    if n_envs is not None:
        raw["n_envs"] = n_envs
    probe_kwargs = {**dict(cfg._evaluate_expression("env_kwargs", raw.get("env_kwargs")) or {}), **(env_kwargs or {})}
    probe = gym.make(env, **probe_kwargs)
    action_dim = int(np.prod(probe.action_space.shape)) if probe.action_space.shape else None
    probe.close()
    model_kwargs, run = cfg.resolve(algo, raw, action_dim=action_dim)
    try:
        demo_settings = DemoSettings.from_value(run["demonstrations"])
    except ValueError as e:
        raise cfg.ConfigError(str(e)) from e
    run["env_kwargs"].update(env_kwargs or {})
    total = int(timesteps if timesteps is not None else float(run["n_timesteps"] or 0))
    if total <= 0:
        raise cfg.ConfigError(f"--timesteps {timesteps!r}: must be > 0 (or set n_timesteps in the config)")
    if cap_buffers:
        if int(model_kwargs.get("buffer_size", 0)) > total:
            model_kwargs["buffer_size"] = max(total, 1000)
        manager_kwargs = model_kwargs.get("manager_kwargs") or {}
        if algo.startswith("h") and int(manager_kwargs.get("buffer_size", 200_000)) > total:  # 200k: ManagerConfig's default
            model_kwargs["manager_kwargs"] = {**manager_kwargs, "buffer_size": max(total, 1000)}
    if model_kwargs.get("overlap_updates_with_env") and vec_env != "subproc":
        # in-process envs compute inside step_wait: the deferred updates would only run later, never alongside
        raise cfg.ConfigError(
            f"overlap_updates_with_env=True with --vec-env {vec_env!r}: the overlap only saves time with the env in its"
            " own process; pass --vec-env subproc (vec_env='subproc'), or drop the override"
        )
    if is_finished(out, total) and resume:
        return TrainResult(None, out, read_evaluations(out / EVAL_FILE), skipped=True)
    out.mkdir(parents=True, exist_ok=True)

    ckpt = out / CHECKPOINT_DIR
    resuming = resume and (ckpt / MODEL_FILE).is_file() and (ckpt / "replay_buffer.pkl").is_file()
    segment = 0
    previous: dict[str, Any] = {}
    if resuming:
        previous = json.loads((out / RUN_FILE).read_text()) if (out / RUN_FILE).is_file() else {}
        segment = int(previous.get("segments", 1))
    prefix = "" if segment == 0 else f"resume{segment}_"

    resolved = {
        "algo": algo,
        "env": env,
        "seed": seed,
        "timesteps": total,
        "n_envs": run["n_envs"],
        "env_kwargs": _jsonable(run["env_kwargs"]),
        "policy": run["policy"],
        "config_file": str(cfg.config_file(algo, config)),
        "overrides": _jsonable(overrides),
        "hyperparams": _jsonable(model_kwargs),
        "demonstrations": _jsonable(run["demonstrations"]),
        "worker_from": None if run["worker_from"] is None else str(run["worker_from"]),
        "eval": {"freq": eval_freq, "episodes": eval_episodes, "seed": eval_seed},
    }
    if resuming and (out / CONFIG_FILE).is_file():
        check_resumed_settings(yaml.safe_load((out / CONFIG_FILE).read_text()), resolved, out)
    vec = _make_vec_env(env, run["n_envs"], run["env_kwargs"], run["monitor_kwargs"], prefix, out, vec_env)
    (out / CONFIG_FILE).write_text(yaml.safe_dump(resolved, sort_keys=False))
    cmd = command if command is not None else shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]])
    with open(out / COMMAND_FILE, "a") as f:
        f.write(cmd + "\n")
    meta: dict[str, Any] = {
        "algo": algo,
        "env": env,
        "seed": seed,
        "timesteps": total,
        "status": "running",
        "segments": segment + 1,
        "git_commit": git_commit(),
        "git_dirty": git_dirty(),  # uncommitted changes in sb3_hier/ when the run started
        "versions": _versions(),
    }
    if resuming and "demonstrations" in previous:
        meta["demonstrations"] = previous["demonstrations"]  # loaded at the start; the checkpointed buffers hold them
    if resuming and "worker_from" in previous:
        meta["worker_from"] = previous["worker_from"]  # copied at the start; the checkpoint holds the worker since
    write_text_atomic(out / RUN_FILE, json.dumps(meta, indent=2))

    tb = str(out / TB_DIR)
    if resuming:
        model = cls.load(ckpt / MODEL_FILE, env=vec, device=device, tensorboard_log=tb, verbose=verbose)
        model.load_replay_buffer(ckpt / "replay_buffer.pkl")  # type: ignore[attr-defined]
        grow_resumed_buffers(model, model_kwargs)
        vec.seed(seed + 7919 * segment)  # fresh, reproducible episodes after the restart
        rows = [r for r in read_evaluations(out / EVAL_FILE) if r["timesteps"] <= model.num_timesteps]
    else:
        policy = cfg.policy_for(algo, run["policy"], model_kwargs)
        model = cls(policy, vec, seed=seed, verbose=verbose, tensorboard_log=tb, device=device, **model_kwargs)
        rows = []
        if run["worker_from"] is not None:
            try:
                copied_ent_coef = model.load_worker(run["worker_from"])  # type: ignore[attr-defined]
            except (ValueError, FileNotFoundError) as e:
                raise cfg.ConfigError(str(e)) from e
            meta["worker_from"] = {"source": str(run["worker_from"]), "ent_coef_copied": copied_ent_coef}
            write_text_atomic(out / RUN_FILE, json.dumps(meta, indent=2))
        if demo_settings is not None:
            meta["demonstrations"] = add_to_model(model, demo_settings, out, env, run["env_kwargs"])
            write_text_atomic(out / RUN_FILE, json.dumps(meta, indent=2))
    remaining = total - int(model.num_timesteps)

    def eval_env() -> gym.Env:
        return make_env(env, run["env_kwargs"])

    evaluator = SuccessEvalCallback(
        eval_env, out, eval_freq, eval_episodes, eval_seed, checkpoint=checkpoint, rows=rows, on_evaluation=on_evaluation
    )
    start = time.perf_counter()
    try:
        if remaining > 0:
            model.learn(
                remaining,
                callback=CallbackList([evaluator, *(demo_settings.callbacks() if demo_settings else []), *callbacks]),
                reset_num_timesteps=not resuming,
                tb_log_name=algo,
                progress_bar=progress_bar,
            )
        if not evaluator.rows or evaluator.rows[-1]["timesteps"] < model.num_timesteps:
            if getattr(evaluator, "model", None) is None:
                evaluator.init_callback(model)
            evaluator.num_timesteps = model.num_timesteps
            evaluator.evaluate()
    finally:
        evaluator.close()
        vec.close()
    model.save(out / MODEL_FILE)
    meta.update(
        status="finished",
        num_timesteps=int(model.num_timesteps),
        wall_seconds=round(time.perf_counter() - start, 1),
        final_eval=evaluator.rows[-1],
    )
    write_text_atomic(out / RUN_FILE, json.dumps(meta, indent=2))
    return TrainResult(model, out, evaluator.rows)
