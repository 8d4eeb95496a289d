"""Shared fixtures: tiny networks and the fast point-mass env keep every algorithm test to seconds."""

import os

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
        "manager_batch_size": 8,
        "buffer_size": 2_000,
        "manager_buffer_size": 500,
        "manager_period": 5,
        "seed": 0,
    }
