"""``sb3-hier quickstart``: the README's main job trains, evaluates both policies, plots and saves (tiny budget here)."""

from __future__ import annotations

import json

from sb3_hier import HierarchicalSAC
from sb3_hier.__main__ import main
from sb3_hier.experiments.train import read_evaluations

ENV = "sb3_hier/PointMass-v0"


def test_quickstart_writes_curve_results_and_model(tmp_path, capsys):
    out = tmp_path / "qs"
    argv = ["quickstart", "--env", ENV, "--timesteps", "300", "--eval-freq", "150", "--eval-episodes", "2",
            "--out", str(out), "--no-progress-bar"]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert (out / "learning_curve.png").stat().st_size > 1000
    evals = read_evaluations(out / "evaluations.csv")
    assert [r["timesteps"] for r in evals] == [150.0, 300.0]
    results = json.loads((out / "results.json").read_text())
    assert results["timesteps"] == 300 and results["success_rate"] == evals[-1]["success_rate"]
    assert results["success_rate_stochastic"] == evals[-1]["success_rate_stochastic"]
    assert "success (deterministic)" in printed and "Deterministic success after 300 steps" in printed
    assert HierarchicalSAC.load(out / "model.zip").num_timesteps == 300
    # a second call does not train again: it reports the finished run
    assert main(argv) == 0
    assert "already holds this finished run" in capsys.readouterr().out


def test_quickstart_names_a_bad_env(tmp_path, capsys):
    import pytest

    with pytest.raises(SystemExit) as e:
        main(["quickstart", "--env", "NoSuchEnv-v0", "--out", str(tmp_path / "x"), "--timesteps", "10"])
    assert e.value.code == 2 and "NoSuchEnv-v0" in capsys.readouterr().err
