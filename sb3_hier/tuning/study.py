"""``sb3-hier tune``: create or resume a study, run its workers until exactly ``--trials`` trials are done, export.

A trial is *done* when it is COMPLETE, PRUNED, or FAIL with a recorded reason (diverged, env error). A FAIL
without one (a killed worker's trial failed by the heartbeat, a Ctrl-C) does not count: the heartbeat's retry
re-queues a killed trial with its parameters, and a resumed study reruns an interrupted slot. Each worker loops:
take the claim lock, fail stale trials, and start a trial only while ``done + running + waiting < N`` (or a trial is
waiting); the lock is released as soon as the trial has been created, so workers train in parallel. A worker with
nothing left to start waits for the other workers' running trials when their failure can be detected (heartbeat),
so a killed worker's trial is always retried by someone.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import socket
import sys
import time
import warnings
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sb3_hier.common.extras import require
from sb3_hier.tuning.objective import INTERRUPTED_ATTR, Objective
from sb3_hier.tuning.spaces import PRUNERS, SAMPLERS, search_space
from sb3_hier.tuning.storage import ClaimLock, StorageSpec, make_storage, parse_storage

# counts / settings_dict are re-exported: they lived here before the exports moved out (tuning/summary.py)
from sb3_hier.tuning.summary import counts, export_study, settings_dict, trial_counts  # noqa: F401

with require("tune", feature=__name__):
    import optuna
    from optuna.storages import BaseStorage
    from optuna.trial import TrialState


@dataclass
class TuneSettings:
    """Everything a worker needs (picklable: workers are spawned processes).

    :param algo: algorithm name.
    :param env: env id.
    :param n_trials: trials to finish in total (across workers, machines and resumed runs).
    :param timesteps: env steps per trial.
    :param out: output folder (trial runs, default SQLite study, exports).
    :param storage: ``--storage`` (None: ``<out>/study.db``).
    :param study_name: study name (default ``<algo>-<env>``).
    :param jobs: worker processes on this machine.
    :param pruner: ``median``, ``hyperband`` or ``none``.
    :param sampler: ``tpe`` or ``random``.
    :param n_evaluations: evaluations (pruning points) per trial.
    :param eval_episodes: episodes per evaluation.
    :param config: base hyperparameter file.
    :param fixed: hyperparameters not searched.
    :param env_kwargs: env kwargs.
    :param seed: training seed of every trial; the sampler seed derives from it.
    :param startup_trials: random trials before TPE models the space (and before the pruner prunes).
    :param heartbeat_interval: seconds between heartbeats (PostgreSQL/RDB).
    :param grace_period: seconds without heartbeat before a trial is failed.
    :param keep_models: keep each trial's model zip.
    """

    algo: str
    env: str
    n_trials: int
    timesteps: int
    out: str
    storage: str | None = None
    study_name: str | None = None
    jobs: int = 1
    pruner: str = "median"
    sampler: str = "tpe"
    n_evaluations: int = 4
    eval_episodes: int = 10
    config: str | None = None
    fixed: dict[str, Any] = field(default_factory=dict)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    startup_trials: int = 5
    heartbeat_interval: int = 60
    grace_period: int | None = None
    keep_models: bool = True

    @property
    def name(self) -> str:
        """The study name."""
        return self.study_name or f"{self.algo}-{self.env.replace('/', '-')}"

    @property
    def spec(self) -> StorageSpec:
        """The parsed storage."""
        return parse_storage(self.storage, self.out)


def check_settings(s: TuneSettings) -> None:
    """Validate ``s`` before anything starts.

    :raises ValueError: naming the argument, its value and the allowed values.
    """
    from sb3_hier.experiments import config as cfg

    cfg.check_algo(s.algo)
    search_space(s.algo)
    cfg.check_env_id(s.env)
    cfg.check_keys(s.algo, s.fixed, source="--hparam")
    if not (isinstance(s.n_trials, int) and s.n_trials >= 1):
        raise ValueError(f"--trials {s.n_trials!r}: must be an integer >= 1")
    if not (isinstance(s.timesteps, int) and s.timesteps >= 1):
        raise ValueError(f"--timesteps {s.timesteps!r}: must be an integer >= 1")
    if not (isinstance(s.jobs, int) and s.jobs >= 1):
        raise ValueError(f"--jobs {s.jobs!r}: must be an integer >= 1")
    if s.pruner not in PRUNERS:
        raise ValueError(f"--pruner {s.pruner!r}: valid: {', '.join(PRUNERS)}")
    if s.sampler not in SAMPLERS:
        raise ValueError(f"--sampler {s.sampler!r}: valid: {', '.join(SAMPLERS)}")
    if not (isinstance(s.n_evaluations, int) and 1 <= s.n_evaluations <= s.timesteps):
        raise ValueError(f"--n-evaluations {s.n_evaluations!r}: must be an integer in 1..--timesteps ({s.timesteps})")
    if s.jobs > 1 and not s.spec.multi_process:
        raise ValueError(
            f"--jobs {s.jobs}: the SQLite storage {s.spec.url} holds one process only (parallel writers hit locking errors); "
            "use --storage postgresql://user@host:port/db or a journal file --storage path.log for several workers"
        )


def make_sampler(name: str, seed: int, startup_trials: int) -> optuna.samplers.BaseSampler:
    """``tpe`` (multivariate, grouped for conditional parameters, constant liar for parallel workers) or ``random``.

    :param name: sampler name.
    :param seed: its seed.
    :param startup_trials: random trials before TPE models the space.
    """
    if name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if name == "tpe":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            return optuna.samplers.TPESampler(
                n_startup_trials=startup_trials, multivariate=True, group=True, constant_liar=True, seed=seed
            )
    raise ValueError(f"--sampler {name!r}: valid: {', '.join(SAMPLERS)}")


def make_pruner(name: str, timesteps: int, n_evaluations: int, startup_trials: int) -> optuna.pruners.BasePruner:
    """``median`` (after ``startup_trials`` trials, not at the first evaluation), ``hyperband`` or ``none``.

    :param name: pruner name.
    :param timesteps: env steps per trial (the resource).
    :param n_evaluations: evaluations per trial.
    :param startup_trials: trials never pruned by the median rule.
    """
    first = max(1, timesteps // n_evaluations)
    if name == "median":
        # Optuna prunes from step == n_warmup_steps on; first + 1 keeps the first evaluation (where, on a sparse task,
        # every trial usually still scores 0 and the median rule would cut on noise) from being a pruning point
        return optuna.pruners.MedianPruner(n_startup_trials=startup_trials, n_warmup_steps=first + 1)
    if name == "hyperband":
        return optuna.pruners.HyperbandPruner(min_resource=first, max_resource=timesteps, reduction_factor=3)
    if name == "none":
        return optuna.pruners.NopPruner()
    raise ValueError(f"--pruner {name!r}: valid: {', '.join(PRUNERS)}")


def claim(study: optuna.Study, n_trials: int, heartbeat: bool) -> str:
    """Decide (under the claim lock) what this worker does next: ``run``, ``wait`` or ``stop``.

    :param study: the study.
    :param n_trials: trials to finish in total.
    :param heartbeat: whether stale running trials are detected (then a worker waits for running ones).
    """
    if heartbeat:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            optuna.storages.fail_stale_trials(study)
    c = trial_counts(study)
    if c["waiting"] > 0 or c["done"] + c["running"] < n_trials:
        return "run"
    if heartbeat and c["running"] > 0:
        return "wait"
    return "stop"


def _goal_ranges(s: TuneSettings) -> list[float] | None:
    if not s.algo.startswith("h"):
        return None
    import gymnasium as gym

    env = gym.make(s.env, **s.env_kwargs)
    try:
        spec = getattr(env.unwrapped, "goal_spec", None)
        return None if spec is None else [float(r) for r in spec.ranges]
    finally:
        env.close()


def _make_storage(s: TuneSettings) -> BaseStorage:
    return make_storage(s.spec, heartbeat_interval=s.heartbeat_interval, grace_period=s.grace_period)


def open_study(s: TuneSettings, worker: int = 0, create: bool = False, storage: BaseStorage | None = None) -> optuna.Study:
    """Load (or create) the study of ``s`` with this worker's sampler and the pruner.

    :param s: settings.
    :param worker: worker index (sampler seeds differ between workers).
    :param create: create the study when missing, and check that an existing one was made for the same algo/env.
    :param storage: the opened storage of ``s.spec`` (``None``: open it here).
    :raises ValueError: when an existing study was created for another algorithm or env.
    """
    storage = _make_storage(s) if storage is None else storage
    pruner = make_pruner(s.pruner, s.timesteps, s.n_evaluations, s.startup_trials)
    if create:
        study = optuna.create_study(storage=storage, study_name=s.name, direction="maximize", load_if_exists=True)
        attrs = study.user_attrs
        mine = {"algo": s.algo, "env": s.env, "timesteps": s.timesteps}
        if not attrs:
            for k, v in mine.items():
                study.set_user_attr(k, v)
        else:
            for k in ("algo", "env"):
                if attrs.get(k) != mine[k]:
                    raise ValueError(
                        f"--study-name {s.name!r}: the study in {s.spec.display} was created for --{k} {attrs.get(k)!r}, "
                        f"not {mine[k]!r}; pick another --study-name"
                    )
    # a different sampler seed per worker and per resume, so parallel workers and resumed runs do not repeat trials;
    # on shared storages also per machine and process (several invocations may start at the same trial count)
    probe = optuna.load_study(study_name=s.name, storage=storage)
    seed = s.seed * 100_003 + 1009 * worker + len(probe.get_trials(deepcopy=False))
    if s.spec.multi_process:
        seed += zlib.crc32(f"{socket.gethostname()}:{os.getpid()}".encode())
    seed %= 2**31
    return optuna.load_study(
        study_name=s.name, storage=storage, sampler=make_sampler(s.sampler, seed, s.startup_trials), pruner=pruner
    )


def run_worker(s: TuneSettings, worker: int = 0, objective: Any = None) -> int:
    """One worker: run trials of the study until ``n_trials`` are done. Returns the number of trials it ran.

    :param s: settings.
    :param worker: worker index.
    :param objective: the objective (default: an :class:`~sb3_hier.tuning.objective.Objective` of ``s``); its
        ``on_trial_start`` attribute is set to the lock release.
    """
    import torch as th

    th.set_num_threads(1)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    spec = s.spec
    study = open_study(s, worker)
    objective = objective or Objective(
        s.algo,
        s.env,
        s.out,
        s.timesteps,
        n_evaluations=s.n_evaluations,
        eval_episodes=s.eval_episodes,
        config=s.config,
        fixed=s.fixed,
        env_kwargs=s.env_kwargs,
        seed=s.seed,
        goal_ranges=_goal_ranges(s),
        keep_models=s.keep_models,
    )
    lock = ClaimLock(spec, s.name) if spec.kind != "sqlite" else None
    ran = 0
    try:
        while True:
            if lock is not None:
                lock.acquire()
            released = False

            def release() -> None:
                nonlocal released
                if not released and lock is not None:
                    lock.release()
                released = True

            try:
                decision = claim(study, s.n_trials, spec.heartbeat)
                if decision == "run":
                    objective.on_trial_start = release
                    study.optimize(objective, n_trials=1, catch=(Exception,), gc_after_trial=True)
                    ran += 1
            finally:
                release()
            if decision == "stop":
                break
            if decision == "wait":
                time.sleep(max(1.0, s.heartbeat_interval / 2))
    except KeyboardInterrupt:
        print(f"worker {worker}: interrupted; finished trials are kept in {spec.display}", file=sys.stderr)
    finally:
        if lock is not None:
            lock.close()
    return ran


def _worker_entry(s: TuneSettings, worker: int) -> None:
    try:
        run_worker(s, worker)
    except KeyboardInterrupt:
        pass


def _recover_sqlite(study: optuna.Study, storage: BaseStorage) -> int:
    """On SQLite (one process, which holds the study's lock now), a RUNNING trial belongs to a dead process: mark it
    interrupted, fail it and re-queue its parameters. Returns how many were recovered.

    Optuna's ``Study`` has no call that edits a trial this process did not start (``Study.tell`` fails it, but runs the
    sampler's ``after_trial`` for it and cannot set a user attribute), so this goes through the storage's public
    :class:`optuna.storages.BaseStorage` methods, as the heartbeat's ``fail_stale_trials`` does.

    :param study: the study, opened on ``storage``.
    :param storage: its storage.
    """
    study_id = storage.get_study_id_from_name(study.study_name)
    n = 0
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        trial_id = storage.get_trial_id_from_study_id_trial_number(study_id, t.number)
        storage.set_trial_user_attr(trial_id, INTERRUPTED_ATTR, True)
        storage.set_trial_state_values(trial_id, state=TrialState.FAIL)
        study.enqueue_trial(t.params, user_attrs={k: v for k, v in t.user_attrs.items() if k != INTERRUPTED_ATTR})
        n += 1
    return n


@dataclass
class TuneResult:
    """What :func:`tune` returns.

    :param study_name: the study.
    :param storage: the storage URL / journal path.
    :param counts: trials by state.
    :param wall_seconds: wall time of this invocation.
    :param files: exported files by kind.
    :param interrupted: True when stopped by Ctrl-C.
    """

    study_name: str
    storage: str
    counts: dict[str, int]
    wall_seconds: float
    files: dict[str, str]
    interrupted: bool = False
    best: dict[str, Any] | None = None


def tune(settings: TuneSettings, export: bool = True) -> TuneResult:
    """Run (or resume) the study of ``settings`` with ``settings.jobs`` workers on this machine, then export.

    :param settings: see :class:`TuneSettings`.
    :param export: write best params, trial table and plots into ``settings.out`` at the end.
    :raises ValueError: on bad settings (see :func:`check_settings`), or when the SQLite study is in use.
    """
    check_settings(settings)
    out = Path(settings.out)
    out.mkdir(parents=True, exist_ok=True)
    spec = settings.spec
    guard: ClaimLock | None = None
    if spec.kind == "sqlite" and spec.lock_path is not None:
        guard = ClaimLock(spec, settings.name)
        if not guard.try_acquire():
            guard.close()
            raise ValueError(
                f"--storage {spec.url}: another process is using this SQLite study (lock {spec.lock_path}); SQLite holds one "
                "process only -- wait for it, or use PostgreSQL / a journal file for parallel workers"
            )
    start = time.perf_counter()
    interrupted = False
    study: optuna.Study | None = None
    c: dict[str, int] = {}
    try:
        storage = _make_storage(settings)
        study = open_study(settings, create=True, storage=storage)
        if guard is not None:
            _recover_sqlite(study, storage)
        logging.getLogger("optuna").setLevel(logging.WARNING)
        if settings.jobs == 1:
            run_worker(settings, 0)
        else:
            ctx = mp.get_context("spawn")
            procs = [
                ctx.Process(target=_worker_entry, args=(settings, i), name=f"tune-worker-{i}") for i in range(settings.jobs)
            ]
            for p in procs:
                p.start()
            try:
                for p in procs:
                    p.join()
            except KeyboardInterrupt:
                interrupted = True
                for p in procs:
                    p.join()
        c = trial_counts(study)
        interrupted = interrupted or c["done"] < settings.n_trials
        files: dict[str, str] = {}
        best = None
        if export:
            files, best = export_study(study, settings, wall_seconds=time.perf_counter() - start)
    except KeyboardInterrupt:
        interrupted = True
        c, files, best = (trial_counts(study) if study is not None else c), {}, None
    finally:
        if guard is not None:
            guard.close()
    return TuneResult(settings.name, spec.display, c, round(time.perf_counter() - start, 1), files, interrupted, best)
