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
           "-params", "learning_starts:50", "batch_size:16", "policy_kwargs:dict(net_arch=[16])"]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=logs)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return logs, proc.stdout


@pytest.mark.slow
def test_zoo_train_uses_our_algorithm_and_config(zoo_run):
    logs, stdout = zoo_run
    run = logs / "hsac" / "sb3_hier-PointMassDense-v0_1"
    assert f"Loading hyperparameters from: {ROOT / 'zoo_configs' / 'hsac.yml'}" in stdout
    assert "manager_period" in stdout  # the config entries printed from zoo_configs/hsac.yml
    model = HierarchicalSAC.load(run / "sb3_hier-PointMassDense-v0.zip")
    assert model.num_timesteps == 300 and model.policy.net_arch == [16]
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


def test_train_without_conf_gets_the_shipped_config_of_our_algorithms():
    from sb3_hier.experiments.config import config_file
    from sb3_hier.zoo import ZOO_ALGOS, with_default_config

    assert set(ZOO_ALGOS) == {"hsac", "hddpg"}
    for algo in ZOO_ALGOS:
        args = ["--algo", algo, "--env", "sb3_hier/PointMass-v0", "-n", "10"]
        assert with_default_config(args) == ["-conf", str(config_file(algo)), *args]
        assert with_default_config([f"--algo={algo}", "-n", "10"])[:2] == ["-conf", str(config_file(algo))]
        # a config given in any spelling rl-zoo3 accepts is left alone (and would win anyway: ours goes first)
        for conf in (["-conf", "x.yml"], ["--conf-file", "x.yml"], ["--conf-file=x.yml"], ["--conf", "x.yml"]):
            assert with_default_config(["--algo", algo, *conf]) == ["--algo", algo, *conf]
    # rl-zoo3's own algorithms keep rl-zoo3's defaults; a command line that cannot be read is rl-zoo3's to report
    for args in (["--algo", "sac", "--env", "Pendulum-v1"], ["--env", "CartPole-v1"], ["--algo"]):
        assert with_default_config(args) == args


@pytest.mark.parametrize("algo", ["hsac", "hddpg"])
def test_zoo_train_without_conf_trains_and_saves(algo, tmp_path, capsys):
    import yaml

    from sb3_hier.experiments.config import ALGOS, config_file, load_config
    from sb3_hier.zoo import main

    overrides = {"learning_starts": 50, "batch_size": 16, "buffer_size": 1000, "policy_kwargs": "dict(net_arch=[16])"}
    code = main(["train", "--algo", algo, "--env", "sb3_hier/PointMass-v0", "-n", "200", "-f", str(tmp_path), "--seed",
                 "0", "--num-threads", "1", "--env-kwargs", "horizon:50",
                 "-params", *(f"{k}:{v}" for k, v in overrides.items())])  # fmt: skip
    assert code == 0
    assert f"Loading hyperparameters from: {config_file(algo)}" in capsys.readouterr().out
    run = tmp_path / algo / "sb3_hier-PointMass-v0_1"
    model = ALGOS[algo].load(run / "sb3_hier-PointMass-v0.zip")
    assert model.num_timesteps == 200 and model._n_updates > 0 and model.policy.net_arch == [16]
    # rl-zoo3 ran with sb3_hier's config entry of the env, the -params on top
    saved = dict(yaml.load((run / "sb3_hier-PointMass-v0" / "config.yml").read_text(), Loader=yaml.UnsafeLoader))
    shipped = load_config(algo, "sb3_hier/PointMass-v0")
    assert set(shipped) <= set(saved)
    assert {k: saved[k] for k in overrides} == {**overrides, "policy_kwargs": {"net_arch": [16]}}  # rl-zoo3 evaluates -params
    assert {k: saved[k] for k in shipped if k not in overrides} == {k: v for k, v in shipped.items() if k not in overrides}


def test_flat_baselines_get_the_shipped_config_only_on_sb3_hier_envs():
    from sb3_hier.experiments.config import config_file
    from sb3_hier.zoo import with_default_config

    args = with_default_config(["--algo", "sac", "--env", "sb3_hier/PointMass-v0", "-n", "100"])
    assert args[:2] == ["-conf", str(config_file("sac"))] and args[2:] == [
        "--algo",
        "sac",
        "--env",
        "sb3_hier/PointMass-v0",
        "-n",
        "100",
    ]
    assert with_default_config(["--algo", "ddpg", "--env", "Pendulum-v1"]) == ["--algo", "ddpg", "--env", "Pendulum-v1"]
    assert with_default_config(["--algo=sac", "--env=sb3_hier/PandaReach-v0"])[1].endswith("sac.yml")


def test_zoo_train_refuses_entries_with_keys_only_sb3_hier_reads(capsys):
    from sb3_hier.experiments.config import DEFAULT_CONFIG_DIR
    from sb3_hier.zoo import main

    conf = str(DEFAULT_CONFIG_DIR / "demos" / "sac.yml")
    assert main(["train", "--algo", "sac", "--env", "sb3_hier/PandaStack-v0", "-conf", conf]) == 2
    err = capsys.readouterr().err
    assert "['demonstrations']" in err and "sb3-hier train" in err
