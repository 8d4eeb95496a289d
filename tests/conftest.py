"""Shared fixtures: tiny networks and the fast point-mass env keep every algorithm test to seconds."""

import os
import subprocess
from pathlib import Path

import pytest
import torch as th

# One torch thread per test process: the suite runs on 2 cores and small nets gain nothing from more.
th.set_num_threads(1)
os.environ.setdefault("MUJOCO_GL", "egl")

TINY = {"net_arch": [16, 16]}


@pytest.fixture
def tiny_kwargs():
    """Constructor kwargs that make HierarchicalSAC/HierarchicalDDPG train in a few seconds."""
    return {
        "policy_kwargs": dict(TINY),
        "learning_starts": 50,
        "batch_size": 16,
        "buffer_size": 2_000,
        "manager_kwargs": {"batch_size": 8, "buffer_size": 500},
        "manager_period": 5,
        "seed": 0,
    }


@pytest.fixture
def tiny_tune_settings():
    """Factory of ``TuneSettings`` for a study of tiny HierarchicalSAC trials on the point mass (seconds per trial).

    ``tiny_tune_settings(out, **overrides)``; shared by the SQLite/journal and the PostgreSQL tuning tests.
    """
    from sb3_hier.tuning.study import TuneSettings

    def make(out, **overrides) -> TuneSettings:
        base = dict(
            algo="hsac",
            env="sb3_hier/PointMass-v0",
            n_trials=3,
            timesteps=240,
            out=str(out),
            n_evaluations=2,
            eval_episodes=2,
            fixed={
                "policy_kwargs": {"net_arch": [16, 16]},
                "learning_starts": 100,
                "buffer_size": 1000,
                "manager_kwargs.buffer_size": 1000,
            },
            env_kwargs={"horizon": 30},
            startup_trials=2,
        )
        base.update(overrides)
        return TuneSettings(**base)  # type: ignore[arg-type]

    return make


@pytest.fixture(scope="session")
def pg_url():
    """URL of a PostgreSQL server: ``$SB3_HIER_TEST_POSTGRES_URL`` when set (``.ci/run`` starts one), else one started
    here with ``.ci/postgres.sh`` for the session and stopped afterwards. Skips, with the reason, when no server can be
    started (no ``initdb``/``pg_ctl`` on the machine). Shared by the tuning and the sweep PostgreSQL tests.
    """
    url = os.environ.get("SB3_HIER_TEST_POSTGRES_URL")
    if url:
        yield url
        return
    pg_dir = f"/tmp/sb3_hier_pg_test_{os.getpid()}"
    script = Path(__file__).resolve().parents[1] / ".ci" / "postgres.sh"
    res = subprocess.run(["bash", str(script), "start", pg_dir], capture_output=True, text=True, timeout=120)
    if res.returncode != 0:
        pytest.skip(f"no PostgreSQL server could be started by {script} (exit {res.returncode}): {res.stderr.strip()[-500:]}")
    try:
        yield res.stdout.strip().splitlines()[-1]
    finally:
        subprocess.run(["bash", str(script), "stop", pg_dir], capture_output=True, timeout=120)
