"""The distributed path against a real PostgreSQL server: two worker processes share one study and finish exactly N
trials (none lost, none duplicated), and a worker killed with SIGKILL mid-trial leaves a trial that the heartbeat
marks FAIL and that is retried with the same parameters.

The server: the ``pg_url`` fixture of ``conftest.py`` (``$SB3_HIER_TEST_POSTGRES_URL`` when set, else one started
with ``.ci/postgres.sh``). Skipped, with the reason, only when no server can be started (no ``initdb``/``pg_ctl`` on
the machine).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import optuna
import pytest
from optuna.trial import TrialState

from sb3_hier.tuning.study import tune

ROOT = Path(__file__).resolve().parents[1]
ENV = "sb3_hier/PointMass-v0"


@pytest.fixture
def settings(tiny_tune_settings, pg_url):
    """``settings(out, name, **overrides)``: the tiny study on the PostgreSQL server, with a 1 s heartbeat."""
    return lambda out, name, **kw: tiny_tune_settings(
        out, storage=pg_url, study_name=name, heartbeat_interval=1, grace_period=3, **{"n_trials": 4, **kw}
    )


@pytest.mark.slow
def test_two_worker_processes_finish_exactly_n_trials(pg_url, tmp_path, settings):
    name = f"two-{uuid.uuid4().hex[:8]}"
    s = settings(tmp_path, name, jobs=2, n_trials=4)
    res = tune(s, export=False)
    trials = optuna.load_study(study_name=name, storage=pg_url).trials
    assert [t.number for t in trials] == [0, 1, 2, 3]  # exactly N trials were created: no extra, none lost
    assert all(t.state in (TrialState.COMPLETE, TrialState.PRUNED) for t in trials), [t.state for t in trials]
    assert res.counts["done"] == 4 and res.counts["running"] == 0 and res.counts["waiting"] == 0
    assert len({t.user_attrs["worker"] for t in trials}) == 2  # both worker processes trained
    assert len({json.dumps(t.params, sort_keys=True) for t in trials}) == 4  # no trial duplicated
    for t in trials:
        assert (Path(t.user_attrs["run_dir"]) / "evaluations.csv").is_file()
    assert res.storage == pg_url
    # a second invocation on the finished study runs nothing
    again = tune(s, export=False)
    assert again.counts["total"] == 4


def _trials(name: str, url: str):
    return optuna.load_study(study_name=name, storage=url).trials


@pytest.mark.slow
def test_killed_worker_trial_is_failed_by_heartbeat_and_retried(pg_url, tmp_path, settings):
    name = f"kill-{uuid.uuid4().hex[:8]}"
    optuna.create_study(study_name=name, storage=pg_url, direction="maximize")  # before the worker: no table race
    cmd = [sys.executable, "-m", "sb3_hier.tune", "--algo", "hsac", "--env", ENV, "--trials", "2",
           "--timesteps", "100000", "--storage", pg_url, "--study-name", name, "--out", str(tmp_path / "killed"),
           "--heartbeat-interval", "1", "--grace-period", "3", "--env-kwarg", "horizon=30",
           "--hparam", "policy_kwargs=dict(net_arch=[16, 16])", "--hparam", "learning_starts=100"]  # fmt: skip
    worker = subprocess.Popen(cmd, cwd=ROOT, env={**os.environ, "OMP_NUM_THREADS": "1"}, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        end = time.time() + 240
        while time.time() < end and worker.poll() is None:
            trials = _trials(name, pg_url)
            if trials and trials[0].state == TrialState.RUNNING:
                break
            time.sleep(0.3)
        assert worker.poll() is None, worker.communicate()[1][-2000:]
        assert _trials(name, pg_url)[0].state == TrialState.RUNNING, "the first worker never started a trial"
        time.sleep(2.0)  # mid-trial, with heartbeats recorded
        os.kill(worker.pid, signal.SIGKILL)
        worker.wait(timeout=30)
    finally:
        if worker.poll() is None:
            worker.kill()
    assert _trials(name, pg_url)[0].state == TrialState.RUNNING  # nobody has noticed yet
    killed_params = _trials(name, pg_url)[0].params

    # another worker (here: this process) finishes the study; on the way the heartbeat fails trial 0 and it is retried
    res = tune(settings(tmp_path / "survivor", name, n_trials=2), export=False)
    trials = _trials(name, pg_url)
    assert trials[0].state == TrialState.FAIL and "failure" not in trials[0].user_attrs
    retries = [t for t in trials if t.system_attrs.get("failed_trial") == 0]
    assert len(retries) == 1
    assert retries[0].state in (TrialState.COMPLETE, TrialState.PRUNED) and retries[0].params == killed_params
    assert res.counts["done"] == 2 and res.counts["running"] == 0 and res.counts["waiting"] == 0
    assert res.counts["total"] == 3  # the killed trial, one new trial, the retry


@pytest.mark.slow
def test_many_workers_claim_exactly_n_trials_under_the_advisory_lock(pg_url, tmp_path, settings):
    """Storage mechanics only (a cheap objective): 4 concurrent workers, 16 trials, never one more."""
    from test_tuning import run_threads

    name = f"lock-{uuid.uuid4().hex[:8]}"
    s = settings(tmp_path, name, n_trials=16, sampler="random")
    ran = run_threads(s, 4)
    trials = _trials(name, pg_url)
    assert sum(ran) == 16 and len(trials) == 16
    assert all(t.state == TrialState.COMPLETE for t in trials)
