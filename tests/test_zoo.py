"""rl-zoo3 runs our algorithms through ``python -m sb3_hier.zoo`` and its plots read the success column."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sb3_hier import HierarchicalSAC

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def zoo_run(tmp_path_factory):
    logs = tmp_path_factory.mktemp("zoo")
    cmd = [sys.executable, "-m", "sb3_hier.zoo", "train", "--algo", "hsac", "--env", "sb3_hier/PointMassDense-v0",
           "-conf", str(ROOT / "zoo_configs" / "hsac.yml"), "-n", "300", "-f", str(logs), "--seed", "0",
           "--num-threads", "1", "--eval-freq", "150", "--eval-episodes", "2", "--env-kwargs", "horizon:50",
           "-params", "learning_starts:50", "batch_size:16", "manager_batch_size:8",
           "policy_kwargs:dict(net_arch=[16])"]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=logs)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return logs, proc.stdout


@pytest.mark.slow
def test_zoo_train_uses_our_algorithm_and_config(zoo_run):
    logs, stdout = zoo_run
    run = logs / "hsac" / "sb3_hier-PointMassDense-v0_1"
    assert "manager_learning_rate" in stdout  # the config entries printed from zoo_configs/hsac.yml
    model = HierarchicalSAC.load(run / "sb3_hier-PointMassDense-v0.zip")
    assert model.num_timesteps == 300 and model.manager_learning_rate == 3e-4 and model.policy.net_arch == [16]
    header = (run / "0.monitor.csv").read_text().splitlines()[1]
    assert header == "r,l,t,is_success"
    assert np.load(run / "evaluations.npz")["timesteps"].tolist() == [150, 300]


@pytest.mark.slow
def test_rl_zoo3_plot_train_reads_success(zoo_run, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sb3_hier.zoo import main

    logs, _ = zoo_run
    seen = []
    monkeypatch.setattr(plt, "show", lambda: seen.append([line.get_ydata() for line in plt.gca().lines]))
    main(["plot_train", "-a", "hsac", "-e", "sb3_hier-PointMassDense-v0", "-f", str(logs), "-y", "success", "-w", "1"])
    assert len(seen) == 1 and len(seen[0]) == 1  # one run, one curve of is_success
    assert len(seen[0][0]) == 300 // 50 and set(np.unique(seen[0][0])) <= {0.0, 1.0}
    plt.close("all")


def test_zoo_rejects_unknown_commands(capsys):
    from sb3_hier.zoo import main

    assert main(["fit"]) == 2
    assert "expected one of train, enjoy" in capsys.readouterr().out
