"""Force / robustness evaluation on a real robosuite env (Panda Reach, very short horizons)."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest

from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.experiments.evaluate import evaluate, load_model
from sb3_hier.experiments.package import package
from sb3_hier.experiments.robustness import robustness
from sb3_hier.experiments.train import train

ENV = "sb3_hier/PandaReach-v0"


@pytest.fixture(scope="module")
def reach_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reach") / "sac"
    train("sac", ENV, out, timesteps=60, hparams=["policy_kwargs=dict(net_arch=[16])", "learning_starts=40", "batch_size=8"],
          env_kwargs={"horizon": 20}, eval_freq=0, eval_episodes=1)  # fmt: skip
    return out


def test_evaluate_under_forces(reach_run):
    rows = evaluate(reach_run, episodes=2, forces=[0, 15])
    model, _ = load_model(reach_run)
    plain = evaluate_success(model, gym.make(ENV, controller="OSC_POSE", horizon=20), 2, seed=10_000)
    assert rows[0]["force"] == 0 and rows[0]["mean_return"] == pytest.approx(plain["mean_return"])  # 0 N = no wrapper
    assert rows[1]["force"] == 15 and rows[1]["mean_return"] != pytest.approx(plain["mean_return"])  # pushed
    noisy = evaluate(reach_run, episodes=2, forces=[0], noise=0.05, friction=(0.5, 1.5), model=model)
    assert noisy[0]["mean_return"] != pytest.approx(plain["mean_return"]) and noisy[0]["friction"] == "0.5-1.5"


def test_robustness_table_and_package_on_panda(reach_run, tmp_path):
    res = robustness([reach_run], tmp_path / "rob", forces=[0, 15], episodes=1)
    assert "| algorithm | 0 N | 15 N |" in res["markdown"] and "| sac |" in res["markdown"]
    pkg = package(reach_run, tmp_path / "pkg", episodes=1)
    results = json.loads((tmp_path / "pkg" / "results.json").read_text())
    assert list(results["per_force"]) == ["0.0", "5.0", "10.0", "15.0"]  # the seed's levels by default on Panda
    cached = json.loads((reach_run / "robustness.json").read_text())
    assert len(cached) == 4  # 0 and 15 from robustness, 5 and 10 added by package
    assert pkg["config"]["env_kwargs"] == {"controller": "OSC_POSE", "horizon": 20}
