"""``sb3-hier sweep --storage``: workers share one grid through an Optuna storage, each cell finishes exactly once.

Two worker processes (``python -m sb3_hier sweep ... --storage``) on a 3-cell grid of tiny SAC runs; one is killed with
SIGKILL mid-run, once its cell has a checkpoint. The other finishes the grid: it claims the dead worker's cell again
(PostgreSQL: the heartbeat fails the trial and the retry callback queues it; journal file: the dead pid on this host)
and resumes it from the checkpoint. PostgreSQL comes from the ``pg_url`` fixture of ``conftest.py`` (skipped when no
server can be started); the journal case needs no server. The queue logic (failed cells and deleted runs queued again
by the next worker, settings checked) runs in-process with a fake ``train`` in milliseconds.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import uuid
from pathlib import Path

import optuna
import pytest
from optuna.storages.journal import JournalFileBackend, JournalStorage
from optuna.trial import TrialState

from sb3_hier.__main__ import main
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.distributed import run_worker
from sb3_hier.experiments.sweep import run_dir, sweep
from sb3_hier.experiments.train import TrainResult

ROOT = Path(__file__).resolve().parents[1]
ENV = "sb3_hier/PointMassDense-v0"
STEPS, EVAL_FREQ = 600, 150
SEEDS = (0, 1, 2)
RUN_ARGS = ["--algos", "sac", "--envs", ENV, "--seeds", *map(str, SEEDS), "--timesteps", str(STEPS),
            "--eval-freq", str(EVAL_FREQ), "--eval-episodes", "2", "--hparam", "policy_kwargs=dict(net_arch=[16, 16])",
            "--hparam", "learning_starts=50", "--hparam", "batch_size=16", "--env-kwarg", "horizon=30",
            "--heartbeat-interval", "1", "--grace-period", "3"]  # fmt: skip


def _open(storage: str, name: str) -> optuna.Study:
    backend = JournalStorage(JournalFileBackend(storage)) if storage.endswith(".log") else storage
    return optuna.load_study(study_name=name, storage=backend)


def _checkpoint_step(out: Path) -> int:
    try:
        return int(json.loads((out / "checkpoint" / "state.json").read_text())["num_timesteps"])
    except (OSError, ValueError, KeyError):
        return 0


def _cell(t: optuna.trial.FrozenTrial) -> tuple[str, str, int]:
    return t.user_attrs["algo"], t.user_attrs["env"], t.user_attrs["seed"]


# ---- argument errors -------------------------------------------------------------------------------------------------


def test_bad_storage_and_conflicting_arguments_name_the_argument(tmp_path, capsys):
    with pytest.raises(ValueError, match="--storage 'nonsense': expected an SQLAlchemy URL"):
        sweep(["sac"], [ENV], [0], tmp_path, storage="nonsense")
    with pytest.raises(cfg.ConfigError, match=r"--storage 'sqlite:///x.db': SQLite holds one process"):
        sweep(["sac"], [ENV], [0], tmp_path, storage="sqlite:///x.db")
    with pytest.raises(cfg.ConfigError, match=r"--jobs 2 with --storage '.*sweep.log'"):
        sweep(["sac"], [ENV], [0], tmp_path, jobs=2, storage=str(tmp_path / "sweep.log"))
    with pytest.raises(cfg.ConfigError, match="--study-name 'x' needs --storage"):
        sweep(["sac"], [ENV], [0], tmp_path, study_name="x")
    with pytest.raises(SystemExit) as exit_info:
        main(["sweep", "--algos", "sac", "--envs", ENV, "--root", str(tmp_path), "--storage", "nonsense"])
    assert exit_info.value.code == 2
    assert "sb3-hier sweep: error: --storage 'nonsense'" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # refused before anything was written


# ---- queue logic, in-process with a fake train -----------------------------------------------------------------------


def _fake_train(fail: set[tuple[str, str, int]], ran: list[tuple[str, str, int]]):
    """A ``train_cell`` that writes a finished run in no time (and raises for the cells in ``fail``, once each)."""

    def train_cell(a: str, e: str, s: int, out: Path) -> TrainResult:
        ran.append((a, e, s))
        if (a, e, s) in fail:
            fail.discard((a, e, s))
            raise RuntimeError("diverged")
        out.mkdir(parents=True, exist_ok=True)
        (out / "model.zip").write_bytes(b"")
        (out / "run.json").write_text(json.dumps({"status": "finished", "num_timesteps": 10}))
        return TrainResult(None, out, [{"timesteps": 10.0, "success_rate": 1.0}])

    return train_cell


def test_failed_cells_and_deleted_runs_are_queued_again_by_the_next_worker(tmp_path):
    storage, root = str(tmp_path / "sweep.log"), tmp_path / "runs"
    grid = [(a, ENV, s) for s in (0, 1) for a in ("sac", "ddpg")]
    settings = {"timesteps": 10, "hparams": {"sac": {}, "ddpg": {}}}
    ran: list[tuple[str, str, int]] = []
    fake = _fake_train({("ddpg", ENV, 0)}, ran)

    def worker(**kw):
        return run_worker(grid, root, storage, fake, settings, 10, verbose=False, **kw)

    rows = worker()
    assert [r["status"].split(":")[0] for r in rows] == ["finished", "failed", "finished", "finished"]
    assert ran == grid  # seed-major, each once
    study = _open(storage, "sweep-runs")
    assert [t.state for t in study.trials].count(TrialState.FAIL) == 1
    assert study.trials[1].user_attrs["error"] == "RuntimeError: diverged"

    assert [r["seed"] for r in worker()] == [0] and ran[-1] == ("ddpg", ENV, 0)  # only the failed cell
    assert worker() == []  # the grid is done
    (run_dir(root, "sac", ENV, 1) / "run.json").unlink()  # a run deleted (or another ROOT): its cell runs again
    assert [(r["algo"], r["seed"]) for r in worker()] == [("sac", 1)]
    complete = [_cell(t) for t in _open(storage, "sweep-runs").trials if t.state == TrialState.COMPLETE]
    assert sorted(set(complete)) == sorted(grid) and len(complete) == 5  # the deleted run's cell twice

    with pytest.raises(cfg.ConfigError, match=r"--study-name 'sweep-runs': .* other settings \(timesteps: 10 there, 20 here"):
        run_worker(grid, root, storage, fake, {**settings, "timesteps": 20}, 20, verbose=False)
    with pytest.raises(cfg.ConfigError, match=r"--study-name 'sweep-runs': .*other settings \(cells: "):
        run_worker(grid[:2], root, storage, fake, settings, 10, verbose=False)
    optuna.create_study(study_name="a-tune-study", storage=JournalStorage(JournalFileBackend(storage))).ask()
    with pytest.raises(cfg.ConfigError, match="--study-name 'a-tune-study': .* is not a sweep"):
        worker(study_name="a-tune-study")


# ---- two worker processes, one killed --------------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["postgresql", "journal"])
def test_killed_worker_cell_is_claimed_again_and_resumes_from_its_checkpoint(kind, request, tmp_path):
    storage = request.getfixturevalue("pg_url") if kind == "postgresql" else str(tmp_path / "sweep.log")
    name, root = f"sweep-{uuid.uuid4().hex[:8]}", tmp_path / "runs"
    cmd = [sys.executable, "-m", "sb3_hier", "sweep", *RUN_ARGS, "--root", str(root), "--storage", storage,
           "--study-name", name]  # fmt: skip
    if kind == "postgresql":
        optuna.storages.RDBStorage(storage)  # Optuna's tables exist before the workers start: our polling cannot race them
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    logs = {w: open(tmp_path / f"{w}.log", "w") for w in ("a", "b")}
    procs = {w: subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT) for w, log in logs.items()}
    host = socket.gethostname()

    def log(w: str) -> str:
        return (tmp_path / f"{w}.log").read_text()[-3000:]

    try:
        # wait until both workers train a cell and worker a's cell has a checkpoint with most of its run still ahead
        study, killed, seen_step, end = None, None, 0, time.time() + 180
        while killed is None and time.time() < end:
            assert procs["a"].poll() is None and procs["b"].poll() is None, log("a") + log("b")
            try:
                study = study or _open(storage, name)
            except KeyError:  # the workers have not created it yet
                time.sleep(0.2)
                continue
            running = study.get_trials(states=(TrialState.RUNNING,))
            mine = {w: [t for t in running if t.user_attrs.get("worker") == f"{host}:{p.pid}"] for w, p in procs.items()}
            if mine["a"] and mine["b"]:
                step = _checkpoint_step(run_dir(root, *_cell(mine["a"][0])))
                if 0 < step <= STEPS - 2 * EVAL_FREQ:
                    killed, seen_step = mine["a"][0], step
            time.sleep(0.1)
        assert killed is not None, "worker a never had a checkpoint mid-run while b trained: " + log("a") + log("b")
        os.kill(procs["a"].pid, signal.SIGKILL)
        procs["a"].wait(timeout=30)
        assert procs["b"].wait(timeout=240) == 0, log("b")
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
        for f in logs.values():
            f.close()

    trials = _open(storage, name).trials
    assert not [t for t in trials if t.state in (TrialState.WAITING, TrialState.RUNNING)]
    complete = [t for t in trials if t.state == TrialState.COMPLETE]
    cells = [("sac", ENV, s) for s in SEEDS]
    assert sorted(_cell(t) for t in complete) == cells  # every cell complete, exactly once
    assert len(trials) == len(cells) + 1  # and one failed trial: the killed worker's
    dead = trials[killed.number]
    assert dead.state == TrialState.FAIL and dead.user_attrs["worker"] == killed.user_attrs["worker"]
    (retry,) = [t for t in complete if _cell(t) == _cell(killed)]
    origin = retry.system_attrs.get("failed_trial") if kind == "postgresql" else retry.user_attrs.get("retry_of")
    assert origin == killed.number
    assert retry.user_attrs["start_step"] >= seen_step > 0  # resumed from the checkpoint, not from step 0
    assert retry.user_attrs["worker"] == f"{host}:{procs['b'].pid}"
    assert f"resume from step {retry.user_attrs['start_step']}" in log("b")
    for cell in cells:
        out = run_dir(root, *cell)
        run = json.loads((out / "run.json").read_text())
        assert run["status"] == "finished" and run["num_timesteps"] == STEPS
        assert run["segments"] == (2 if cell == _cell(killed) else 1)
        evals = [int(float(line.split(",")[0])) for line in (out / "evaluations.csv").read_text().splitlines()[1:]]
        assert evals == list(range(EVAL_FREQ, STEPS + 1, EVAL_FREQ))  # nothing lost or repeated by the resume
