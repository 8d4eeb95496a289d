"""Force / robustness evaluation on a real robosuite env (Panda Reach, very short horizons)."""

from __future__ import annotations

import json
import shutil

import gymnasium as gym
import pytest

from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.envs.experts import ScriptedExpert
from sb3_hier.experiments.evaluate import evaluate, load_model
from sb3_hier.experiments.package import package
from sb3_hier.experiments.robustness import robustness
from sb3_hier.experiments.train import train

ENV = "sb3_hier/PandaReach-v0"


@pytest.fixture(scope="module")
def reach_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reach") / "sac"
    train("sac", ENV, out, timesteps=60, hparams=["policy_kwargs=dict(net_arch=[16])", "learning_starts=40", "batch_size=8"],
          env_kwargs={"controller": "OSC_POSE", "horizon": 20}, eval_freq=0, eval_episodes=1)  # fmt: skip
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
    assert len(cached) == 5  # 0 and 15 from robustness, 5 and 10 added by package, and the model they belong to
    assert pkg["config"]["env_kwargs"] == {"controller": "OSC_POSE", "horizon": 20}


def test_robustness_noise_friction_columns_and_expert_row_on_panda(reach_run, tmp_path):
    run = tmp_path / "run"  # a copy, so that the cache of reach_run stays as the test above expects
    shutil.copytree(reach_run, run)
    (run / "robustness.json").unlink(missing_ok=True)
    res = robustness([run], tmp_path / "rob", forces=[0], noises=[0.5], frictions=["0.5-1.5"], episodes=1, expert=True)
    md = res["markdown"]
    assert "| algorithm | 0 N | noise 0.5 | friction 0.5-1.5 |" in md
    assert md.rstrip().splitlines()[-1].startswith("| expert |") and "scripted policy" in md and not res["notes"]
    cells = {(r["algo"], r["perturbation"]): r for r in res["rows"]}
    assert len(cells) == 6 and all(r["episodes"] == 1 for r in res["rows"])
    # the run's cells come from the wrappers `evaluate` builds for --noise / --friction
    model, _ = load_model(run)
    for label, kw in (("0 N", {}), ("noise 0.5", {"noise": 0.5}), ("friction 0.5-1.5", {"friction": (0.5, 1.5)})):
        ref = evaluate(run, episodes=1, model=model, **kw)[0]
        assert cells[("sac", label)]["mean_return"] == pytest.approx(ref["mean_return"]), label
    assert cells[("sac", "noise 0.5")]["mean_return"] != pytest.approx(cells[("sac", "0 N")]["mean_return"])
    assert cells[("sac", "friction 0.5-1.5")]["friction"] == "0.5-1.5"
    assert set(json.loads((run / "robustness.json").read_text())) == {
        "force=0.0|episodes=1|seed=10000|deterministic=True",
        "force=0.0|episodes=1|seed=10000|deterministic=True|noise=0.5",
        "force=0.0|episodes=1|seed=10000|deterministic=True|friction=0.5-1.5",
        "model",
    }
    # the expert row: ScriptedExpert on the run's env kwargs (OSC_POSE, horizon 20), the same seeded episode
    env = gym.make(ENV, controller="OSC_POSE", horizon=20)
    plain = evaluate_success(ScriptedExpert(env), env, 1, seed=10_000)
    env.close()
    assert cells[("expert", "0 N")]["mean_return"] == pytest.approx(plain["mean_return"])
    assert cells[("expert", "noise 0.5")]["mean_return"] != pytest.approx(plain["mean_return"])
    assert "expert" in {a["algo"] for a in res["aggregate"]}


def test_robustness_table_with_both_action_modes_says_which_rows_sample(reach_run, tmp_path):
    # the note under the table comes from the modes actually evaluated: deterministic and sampled rows beside the expert
    run = tmp_path / "run"  # a copy, so that the cache of reach_run stays as the tests above expect
    shutil.copytree(reach_run, run)
    res = robustness([run], tmp_path / "rob", forces=[0], episodes=1, expert=True, modes=["deterministic", "stochastic"])
    note = "the (stochastic) rows sample their actions; the other rows and the expert row act deterministically"
    assert res["notes"] == [note] and f"Note: {note}" in res["markdown"]
    assert {(r["algo"], r["mode"]) for r in res["rows"]} == {("sac", "deterministic"), ("sac", "stochastic"),
                                                               ("expert", "deterministic")}  # fmt: skip


def test_robustness_has_an_expert_row_for_joint_torque(tmp_path):
    run = tmp_path / "jt"
    train("sac", ENV, run, timesteps=20, hparams=["policy_kwargs=dict(net_arch=[16])", "learning_starts=10", "batch_size=8"],
          env_kwargs={"controller": "JOINT_TORQUE", "horizon": 10}, eval_freq=0, eval_episodes=1)  # fmt: skip
    res = robustness([run], tmp_path / "rob", forces=[0, 15], episodes=1, expert=True)
    assert {r["algo"] for r in res["rows"]} == {"sac", "expert"} and "| expert |" in res["markdown"] and not res["notes"]
    # the Jacobian-transpose expert on the run's env kwargs, the same seeded episode
    env = gym.make(ENV, controller="JOINT_TORQUE", horizon=10)
    plain = evaluate_success(ScriptedExpert(env), env, 1, seed=10_000)
    env.close()
    expert_rows = {r["force"]: r for r in res["rows"] if r["algo"] == "expert"}
    assert expert_rows[0.0]["mean_return"] == pytest.approx(plain["mean_return"])
    assert expert_rows[15.0]["mean_return"] != pytest.approx(plain["mean_return"])


def test_robustness_measures_the_expert_once_per_output_folder(tmp_path, monkeypatch):
    import sb3_hier.experiments.robustness as rob

    run = tmp_path / "jt"
    train("sac", ENV, run, timesteps=20, hparams=["policy_kwargs=dict(net_arch=[16])", "learning_starts=10", "batch_size=8"],
          env_kwargs={"controller": "JOINT_TORQUE", "horizon": 10}, eval_freq=0, eval_episodes=1)  # fmt: skip
    asked: list[list[float]] = []
    measure = rob.evaluate_expert_rows

    def counted(env_id, env_kwargs, cells, *args, **kwargs):
        asked.append([c.force for c in cells])
        return measure(env_id, env_kwargs, cells, *args, **kwargs)

    monkeypatch.setattr(rob, "evaluate_expert_rows", counted)
    first = robustness([run], tmp_path / "rob", forces=[0, 15], episodes=1, expert=True)
    again = robustness([run], tmp_path / "rob", forces=[0, 15, 20], episodes=1, expert=True)
    assert [f for a in asked for f in a] == [0.0, 15.0, 20.0]  # the second call measures only the new column
    experts = [{r["force"]: r["mean_return"] for r in res["rows"] if r["algo"] == "expert"} for res in (first, again)]
    assert experts[1][0.0] == experts[0][0.0] and experts[1][15.0] == experts[0][15.0] and 20.0 in experts[1]
    robustness([run], tmp_path / "other", forces=[0], episodes=1, expert=True)
    robustness([run], tmp_path / "rob", forces=[0], episodes=2, expert=True)
    assert asked[-2:] == [[0.0], [0.0]]  # another folder, or other episodes, measure again
