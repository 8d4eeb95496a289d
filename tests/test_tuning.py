"""The tuner end to end on the embedded SQLite default (no server): exports, best params back into ``train``, a
diverging (NaN) trial recorded while the study goes on, resume, Ctrl-C keeps finished trials, single-process guard.

Tiny budgets: PointMass with horizon 30, nets [16, 16], 200-300 steps per trial.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import sys
import threading
import time
from pathlib import Path

import optuna
import pytest
import yaml
from optuna.trial import TrialState

from sb3_hier.tuning.study import TuneSettings, open_study, trial_counts, tune

ENV = "sb3_hier/PointMass-v0"
ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:overflow encountered in cast:RuntimeWarning")  # the enqueued trial overflows on purpose
def test_sqlite_default_nan_trial_exports_best_params_and_resume(tmp_path, tiny_tune_settings):
    s = tiny_tune_settings(tmp_path / "study")
    study = open_study(s, create=True)
    # an enqueued trial whose intrinsic reward overflows: NaN in the critic targets, then in the actor's outputs
    study.enqueue_trial({}, user_attrs={"hparams": {"worker_kwargs.intrinsic_reward_scale": 1e300}})
    res = tune(s)
    assert s.spec.kind == "sqlite" and (tmp_path / "study" / "study.db").is_file()
    assert res.counts["done"] == 3 and res.counts["total"] == 3 and not res.interrupted
    trials = optuna.load_study(study_name=s.name, storage=s.spec.url).trials
    nan_trial = trials[0]
    assert nan_trial.state == TrialState.FAIL
    assert nan_trial.user_attrs["failure"].startswith("diverged:") and "nan" in nan_trial.user_attrs["failure"]
    assert all(t.state in (TrialState.COMPLETE, TrialState.PRUNED) for t in trials[1:])  # the study went on
    for t in trials[1:]:
        assert set(t.intermediate_values) == {120, 240}  # reported at each evaluation
    out = tmp_path / "study"
    for name in ("trials.csv", "trials.md", "summary.json", "optimization_history.png", "best_hsac.yml"):
        assert (out / name).is_file(), name
    assert "diverged" in (out / "trials.md").read_text()

    # the best-params file is a ready zoo_configs file that train() takes
    best = yaml.safe_load((out / "best_hsac.yml").read_text())[ENV]
    bt = optuna.load_study(study_name=s.name, storage=s.spec.url).best_trial
    assert best["manager_period"] == bt.params["manager_period"]
    assert best["gamma"] == pytest.approx(1 - bt.params["one_minus_gamma"])
    assert best["policy_kwargs"] == "dict(net_arch=[16, 16])"
    from sb3_hier.experiments.train import train

    run = train("hsac", ENV, tmp_path / "retrain", timesteps=150, config=out / "best_hsac.yml", env_kwargs={"horizon": 30},
                eval_freq=0, eval_episodes=1, checkpoint=False)  # fmt: skip
    assert run.model.manager_period == bt.params["manager_period"]
    assert run.model.gamma == pytest.approx(best["gamma"])

    # resuming with a larger budget continues the same study (no new study, finished trials kept)
    res2 = tune(tiny_tune_settings(tmp_path / "study", n_trials=4), export=False)
    assert res2.counts["done"] == 4 and res2.counts["total"] == 4


def test_sqlite_refuses_a_second_process(tmp_path, tiny_tune_settings):
    from sb3_hier.tuning.storage import ClaimLock

    s = tiny_tune_settings(tmp_path / "busy")
    (tmp_path / "busy").mkdir()
    holder = ClaimLock(s.spec, s.name)
    assert holder.try_acquire()
    try:
        with pytest.raises(ValueError, match="another process is using this SQLite study"):
            tune(s)
    finally:
        holder.close()


def _sqlite_states(db: Path) -> list[str]:
    """Trial states read from the SQLite file directly (no Optuna: it would create tables while the tuner does)."""
    if not db.is_file():
        return []
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1)
    try:
        return [row[0] for row in con.execute("SELECT state FROM trials ORDER BY number")]
    except sqlite3.Error:
        return []
    finally:
        con.close()


@pytest.mark.slow
def test_ctrl_c_stops_cleanly_keeping_finished_trials_then_resumes(tmp_path, capsys, tiny_tune_settings):
    """A real SIGINT to this process while trial 1 trains: the CLI returns 130, trial 0 is kept, trial 1 is marked
    interrupted (not counted), and the same command continues the study to the requested number."""
    from sb3_hier.tuning.cli import main

    out = tmp_path / "int"
    argv = ["--algo", "hsac", "--env", ENV, "--trials", "2", "--timesteps", "240", "--out", str(out),
            "--n-evaluations", "2", "--eval-episodes", "2", "--env-kwarg", "horizon=30",
            "--hparam", "policy_kwargs=dict(net_arch=[16, 16])", "--hparam", "learning_starts=100"]  # fmt: skip
    done = threading.Event()

    def interrupt_during_trial_1() -> None:
        end = time.time() + 300
        while time.time() < end and not done.is_set():
            states = _sqlite_states(out / "study.db")
            if len(states) >= 2 and states[1] == "RUNNING":
                time.sleep(0.3)
                os.kill(os.getpid(), signal.SIGINT)
                return
            time.sleep(0.1)

    watcher = threading.Thread(target=interrupt_during_trial_1, daemon=True)
    watcher.start()
    try:
        rc = main(argv)
    finally:
        done.set()
        watcher.join()
    assert rc == 130
    assert "run the same command again to continue" in capsys.readouterr().err
    s = tiny_tune_settings(out, n_trials=2)
    trials = optuna.load_study(study_name=s.name, storage=s.spec.url).trials
    assert trials[0].state == TrialState.COMPLETE  # kept
    assert trials[1].state == TrialState.FAIL and trials[1].user_attrs.get("interrupted")
    assert (out / "trials.csv").is_file()  # exports of what was finished
    assert main(argv) == 0  # resume: the interrupted slot is rerun
    c = trial_counts(optuna.load_study(study_name=s.name, storage=s.spec.url))
    assert c["done"] == 2 and c["complete"] + c["pruned"] == 2 and c["running"] == 0 and c["total"] == 3


def test_sqlite_trial_of_a_dead_process_is_failed_marked_interrupted_and_requeued(tmp_path, tiny_tune_settings):
    """``tune`` on SQLite finds a RUNNING trial left by a killed process: it is failed (not counted), marked
    interrupted, and its parameters and user attributes are queued again, all through public Optuna API."""
    from sb3_hier.tuning.study import _make_storage, _recover_sqlite

    s = tiny_tune_settings(tmp_path)
    storage = _make_storage(s)
    study = open_study(s, create=True, storage=storage)
    dead = study.ask()
    learning_rate = dead.suggest_float("learning_rate", 1e-5, 1e-3, log=True)
    dead.set_user_attr("hparams", {"batch_size": 64})
    assert _recover_sqlite(study, storage) == 1
    trials = optuna.load_study(study_name=s.name, storage=s.spec.url).trials
    assert trials[0].state == TrialState.FAIL
    assert trials[0].user_attrs == {"hparams": {"batch_size": 64}, "interrupted": True}
    assert trials[1].state == TrialState.WAITING and trials[1].user_attrs == {"hparams": {"batch_size": 64}}
    assert trial_counts(study)["done"] == 0
    again = study.ask()
    assert again.number == 1 and again.suggest_float("learning_rate", 1e-5, 1e-3, log=True) == learning_rate


class FakeObjective:
    """A cheap objective for storage mechanics: samples the real search space, sleeps a little, returns a number."""

    def __init__(self) -> None:
        self.on_trial_start = None

    def __call__(self, trial: optuna.Trial) -> float:
        if self.on_trial_start is not None:
            self.on_trial_start()
        from sb3_hier.tuning.spaces import search_space

        search_space("hsac").sample(trial, 2, 1, None)
        time.sleep(0.001)
        return float(trial.params["learning_rate"])


def run_threads(s: TuneSettings, n_workers: int) -> list[int]:
    """``n_workers`` workers (threads, each with its own storage connection and claim lock) on one study."""
    from sb3_hier.tuning.study import run_worker

    open_study(s, create=True)
    ran = [0] * n_workers

    def work(i: int) -> None:
        ran[i] = run_worker(s, i, objective=FakeObjective())

    threads = [threading.Thread(target=work, args=(i,)) for i in range(n_workers)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return ran


@pytest.mark.slow
def test_journal_storage_workers_claim_exactly_n_trials(tmp_path, tiny_tune_settings):
    s = tiny_tune_settings(tmp_path, storage=str(tmp_path / "study.log"), n_trials=12, sampler="random")
    assert s.spec.kind == "journal"
    ran = run_threads(s, 4)
    study = optuna.load_study(study_name=s.name, storage=optuna.storages.JournalStorage(
        optuna.storages.journal.JournalFileBackend(str(tmp_path / "study.log"))))  # fmt: skip
    assert sum(ran) == 12 and len(study.trials) == 12
    assert all(t.state == TrialState.COMPLETE for t in study.trials)
    assert sum(r > 0 for r in ran) >= 2


def test_rl_zoo3_optimize_runs_our_sampler(tmp_path, monkeypatch):
    """rl-zoo3's own ``--optimize`` loop with the hsac sampler registered by ``register_with_rl_zoo3``."""
    from rl_zoo3.train import train as zoo_train

    from sb3_hier.tuning import register_with_rl_zoo3
    from sb3_hier.zoo import register

    register()
    register_with_rl_zoo3()
    monkeypatch.chdir(tmp_path)
    argv = ["zoo", "--algo", "hsac", "--env", ENV, "-conf", str(ROOT / "zoo_configs" / "hsac.yml"), "-optimize",
            "--n-trials", "1", "--n-timesteps", "200", "--n-evaluations", "1", "--eval-episodes", "1", "-f", "logs",
            "--sampler", "random", "--pruner", "none", "-params", "learning_starts:100", "buffer_size:1000",
            "--env-kwargs", "horizon:30"]  # fmt: skip
    monkeypatch.setattr(sys, "argv", argv)
    zoo_train()
    reports = list((tmp_path / "logs" / "hsac").glob("report_*.csv"))
    assert reports and "params_manager_period" in reports[0].read_text()
