"""``sb3-hier sweep --storage URL``: any number of workers, on any machines, share one sweep through an Optuna storage.

Why Optuna, not Ray or submitit: it is already the ``tune`` extra (no new dependency), ``--storage`` takes the same
PostgreSQL URLs and journal files as ``tune``, and Optuna gives both pieces a work queue needs. Its waiting trials are
popped atomically, and RDB heartbeats with :class:`~optuna.storages.RetryHeartbeatStaleTrialCallback` put back the
trial of a dead worker. So a cell is one trial, and nothing here schedules anything.

One study per sweep (``--study-name``, default ``sweep-<ROOT's folder name>``). Its ``sweep`` user attribute holds the
grid and the settings; a worker started with other settings is refused. A worker's start queues one WAITING trial
(user attributes ``algo``, ``env``, ``seed``) for every cell that has no waiting, running or complete trial. A complete
trial counts only while its run folder in ROOT is finished, so failed cells and deleted runs are queued again. Then the
worker loops under the claim lock (:class:`~sb3_hier.tuning.storage.ClaimLock`): it pops a waiting trial, releases the
lock and trains the cell in its own process (not a child, which a killed worker would leave running) into
``ROOT/<algo>/<env-slug>_<seed>/``, resuming from the checkpoint there. The trial becomes COMPLETE once ``run.json``
says finished. The worker waits while cells run elsewhere and stops when none is waiting or running.

Dead workers: on PostgreSQL (any RDB URL) the heartbeat stops. After ``--grace-period`` the next worker's
``fail_stale_trials`` marks the trial FAIL and the retry callback queues the cell again. It then resumes from its
checkpoint. Journal files have no heartbeat. Each trial records its worker as ``host:pid``, and a running trial whose
worker is dead *on this host* is failed and queued again. A worker dead on another host keeps its cell until the
command is started again on that host.
"""

from __future__ import annotations

import json
import os
import socket
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from sb3_hier.common.extras import require
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.common import CHECKPOINT_DIR
from sb3_hier.experiments.sweep import run_dir
from sb3_hier.experiments.train import TrainResult, is_finished

with require("tune", feature="sb3-hier sweep --storage"):
    import optuna
    from optuna.storages import BaseStorage
    from optuna.trial import TrialState

    from sb3_hier.tuning.storage import ClaimLock, StorageSpec, make_storage, parse_storage

Cell = tuple[str, str, int]
#: ``train_cell(algo, env, seed, out)``: one run of the grid
TrainCell = Callable[[str, str, int, Path], TrainResult]


def check_storage(storage: str) -> StorageSpec:
    """Parse ``--storage`` for a sweep: a PostgreSQL/RDB URL or a journal file (SQLite holds one process only).

    :param storage: the ``--storage`` value.
    :raises ValueError: on a form that :func:`~sb3_hier.tuning.storage.parse_storage` rejects.
    :raises ConfigError: on SQLite.
    """
    spec = parse_storage(storage, ".")
    if spec.kind == "sqlite":
        raise cfg.ConfigError(
            f"--storage {storage!r}: SQLite holds one process only; sweep workers need postgresql://user@host:port/db or a "
            "journal file (path.log). On one machine without a server, use --jobs N and no --storage"
        )
    return spec


def default_study_name(root: str | Path) -> str:
    """``sweep-<name of ROOT's folder>`` (the same on every machine, wherever the shared folder is mounted)."""
    return f"sweep-{Path(root).resolve().name}"


def jsonable(value: Any) -> Any:
    """``value`` as JSON gives it back (tuples as lists, other objects as their ``repr``), for storing and comparing."""
    return json.loads(json.dumps(value, sort_keys=True, default=repr))


def _cell(attrs: dict[str, Any]) -> Cell | None:
    return (attrs["algo"], attrs["env"], int(attrs["seed"])) if {"algo", "env", "seed"} <= set(attrs) else None


def _queue(study: optuna.Study, cell: Cell, **extra: Any) -> None:
    a, e, s = cell
    study.enqueue_trial({}, user_attrs={"algo": a, "env": e, "seed": s, **extra})


def checkpoint_step(out: Path) -> int:
    """The env steps of ``out``'s checkpoint (0 when there is none)."""
    try:
        return int(json.loads((out / CHECKPOINT_DIR / "state.json").read_text())["num_timesteps"])
    except (OSError, ValueError, KeyError):
        return 0


def open_sweep(
    backend: BaseStorage,
    spec: StorageSpec,
    name: str,
    grid: Sequence[Cell],
    root: str | Path,
    settings: dict[str, Any],
    timesteps: int | None,
) -> tuple[optuna.Study, list[Cell]]:
    """Create or load the sweep's study, check its settings, queue the cells that need a run (call under the lock).

    :param backend: the opened storage.
    :param spec: its parsed ``--storage``.
    :param name: the study name.
    :param grid: the cells, in training order.
    :param root: the sweep folder.
    :param settings: everything the runs depend on (stored on a new study, compared on an existing one).
    :param timesteps: env steps per run (None: each config's), for :func:`~sb3_hier.experiments.train.is_finished`.
    :return: the study and the cells queued now.
    :raises ConfigError: when the study was started with other settings, or is not a sweep.
    """
    study = optuna.create_study(storage=backend, study_name=name, direction="maximize", load_if_exists=True)
    mine = jsonable({**settings, "cells": sorted(grid)})
    stored = study.user_attrs.get("sweep")
    if stored is None and (study.user_attrs or study.get_trials(deepcopy=False)):
        raise cfg.ConfigError(f"--study-name {name!r}: the study in {spec.display} is not a sweep; pick another --study-name")
    if stored is None:
        study.set_user_attr("sweep", mine)
    elif stored != mine:
        diff = "; ".join(f"{k}: {stored.get(k)!r} there, {mine.get(k)!r} here" for k in sorted(set(stored) | set(mine))
                         if stored.get(k) != mine.get(k))  # fmt: skip
        raise cfg.ConfigError(
            f"--study-name {name!r}: the sweep in {spec.display} was started with other settings ({diff}); run the same "
            "command on every worker, or pick another --study-name"
        )
    live: set[Cell] = set()
    for t in study.get_trials(deepcopy=False):
        cell = _cell(t.user_attrs)
        if cell is None or t.state not in (TrialState.WAITING, TrialState.RUNNING, TrialState.COMPLETE):
            continue
        if t.state != TrialState.COMPLETE or is_finished(run_dir(root, *cell), timesteps):
            live.add(cell)
    queued = [c for c in grid if c not in live]
    for cell in queued:
        _queue(study, cell)
    return study, queued


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a killed process not yet reaped by its parent still answers kill(pid, 0)
        return Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def _local_pid(trial: optuna.trial.FrozenTrial) -> int | None:
    """The pid of the trial's worker when that worker runs on this host."""
    host, _, pid = str(trial.user_attrs.get("worker", "")).rpartition(":")
    return int(pid) if host == socket.gethostname() and pid.isdigit() else None


def requeue_dead_local(study: optuna.Study, backend: BaseStorage) -> list[int]:
    """Journal storage: fail the running trials whose worker on this host is dead, queue their cells again.

    :return: the numbers of the failed trials.
    """
    study_id = backend.get_study_id_from_name(study.study_name)
    failed = []
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        pid, cell = _local_pid(t), _cell(t.user_attrs)
        if pid is None or cell is None or _alive(pid):
            continue
        trial_id = backend.get_trial_id_from_study_id_trial_number(study_id, t.number)
        if backend.set_trial_state_values(trial_id, TrialState.FAIL):
            _queue(study, cell, retry_of=t.number)
            failed.append(t.number)
    return failed


def next_step(study: optuna.Study, backend: BaseStorage, spec: StorageSpec) -> str:
    """Under the lock: fail dead workers' trials, then ``run`` (a cell is waiting), ``wait`` or ``stop``."""
    if spec.heartbeat:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            optuna.storages.fail_stale_trials(study)
    else:
        requeue_dead_local(study, backend)
    trials = study.get_trials(deepcopy=False, states=(TrialState.WAITING, TrialState.RUNNING))
    if any(t.state == TrialState.WAITING for t in trials):
        return "run"
    # a running cell whose worker's death we can detect may come back: wait for it (journal: this host's workers only)
    return "wait" if any(spec.heartbeat or _local_pid(t) is not None for t in trials) else "stop"


def run_worker(
    grid: Sequence[Cell],
    root: str | Path,
    storage: str,
    train_cell: TrainCell,
    settings: dict[str, Any],
    timesteps: int | None = None,
    study_name: str | None = None,
    heartbeat_interval: int = 60,
    grace_period: int | None = None,
    verbose: bool = True,
) -> list[dict[str, Any]]:
    """One sweep worker: claim a cell, train it, repeat until no cell of the grid is waiting or running.

    :param grid: the cells, in training order.
    :param root: the shared sweep folder.
    :param storage: ``--storage`` (PostgreSQL/RDB URL or journal file).
    :param train_cell: trains one cell into its run folder (resuming from its checkpoint).
    :param settings: what the runs depend on; every worker of the study must pass the same.
    :param timesteps: env steps per run (None: each config's).
    :param study_name: the study (default :func:`default_study_name`).
    :param heartbeat_interval: seconds between heartbeats (RDB storages).
    :param grace_period: seconds without heartbeat before a cell is failed and queued again (default 2 × interval + 5).
    :param verbose: print one line per claim, run and wait.
    :return: one row per cell this worker ran: ``algo``, ``env``, ``seed``, ``out``, ``status``, ``trial``.
    :raises ValueError: on a bad ``storage``, ``heartbeat_interval`` or ``grace_period``.
    :raises ConfigError: on SQLite, or a study started with other settings.
    """
    spec = check_storage(storage)
    grid = list(dict.fromkeys(grid))  # a cell named twice (--seeds 0 0) is one cell
    name = study_name or default_study_name(root)
    me = f"{socket.gethostname()}:{os.getpid()}"
    say = print if verbose else (lambda *a, **k: None)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    rows: list[dict[str, Any]] = []
    lock = ClaimLock(spec, name)
    try:
        lock.acquire()  # before the storage opens: the first workers on a new database do not race to create its tables
        try:
            backend = make_storage(spec, heartbeat_interval=heartbeat_interval, grace_period=grace_period)
            study, queued = open_sweep(backend, spec, name, grid, root, settings, timesteps)
        finally:
            lock.release()
        done = len({_cell(t.user_attrs) for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))})
        say(f"sweep  study {name!r} on {spec.display}: {len(grid)} cells, {done} complete, {len(queued)} queued now; "
            f"worker {me}", flush=True)  # fmt: skip

        def objective(trial: optuna.Trial) -> float:
            cell = _cell(trial.user_attrs)
            if cell is None:  # only queued cells are popped (a waiting trial was checked for under the lock)
                raise RuntimeError(f"trial {trial.number} of study {name!r} names no cell: {trial.user_attrs}")
            a, e, s = cell
            out = run_dir(root, a, e, s)
            start = checkpoint_step(out)
            for key, value in {"worker": me, "start_step": start, "run_dir": str(out)}.items():
                trial.set_user_attr(key, value)
            lock.release()  # the trial is claimed: other workers may claim theirs while this one trains
            resume = f", resume from step {start}" if start else ""
            say(f"claim  {a} {e} seed {s} (trial {trial.number}) -> {out}{resume}", flush=True)
            row = {"algo": a, "env": e, "seed": s, "out": str(out), "trial": trial.number}
            try:
                res = train_cell(a, e, s, out)
            except KeyboardInterrupt:
                _queue(study, (a, e, s))  # stopped by hand: another worker resumes the cell
                raise
            except Exception as ex:  # the trial fails; the next start of a worker queues the cell again
                rows.append({**row, "status": f"failed: {type(ex).__name__}: {ex}"})
                trial.set_user_attr("error", f"{type(ex).__name__}: {ex}"[:2000])
                say(f"failed   {a} {e} seed {s}: {type(ex).__name__}: {ex}", flush=True)
                raise
            rows.append({**row, "status": "skipped" if res.skipped else "finished"})
            say(f"{rows[-1]['status']:<8} {a} {e} seed {s}", flush=True)
            return float(res.final["success_rate"]) if res.final else 0.0

        waiting_for = -1
        while True:
            lock.acquire()
            try:
                step = next_step(study, backend, spec)
                if step == "run":
                    study.optimize(objective, n_trials=1, catch=(Exception,), gc_after_trial=True)
            finally:
                lock.release()
            if step == "stop":
                break
            if step == "wait":
                running = len(study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)))
                if running != waiting_for:
                    say(f"wait   for {running} cell(s) running on other workers", flush=True)
                    waiting_for = running
                time.sleep(max(1.0, min(heartbeat_interval / 2, 10.0)))
    finally:
        lock.close()
    trials = study.get_trials(deepcopy=False)
    done = len({_cell(t.user_attrs) for t in trials if t.state == TrialState.COMPLETE})
    elsewhere = [t for t in trials if t.state == TrialState.RUNNING]
    note = f"; {len(elsewhere)} still running on workers of other hosts (journal: no heartbeat)" if elsewhere else ""
    say(f"sweep  {done} of {len(grid)} cells complete in study {name!r}{note}", flush=True)
    return rows
