"""The manager ablation (sb3_hier.common.ablation, ``sb3-hier evaluate --manager-ablation``): the worker gets exactly
the sub-goals each mode prescribes on the model's clock, "manager" is the full policy, attainment is measured at the
windows' ends, and flat models are refused. Mechanics only: the models are tiny and barely trained."""

from __future__ import annotations

import csv
import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import SAC
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_hier import HierarchicalSAC
from sb3_hier.__main__ import main
from sb3_hier.common.ablation import DEFAULT_MODES, format_ablation, hierarchy_verdict, manager_ablation
from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.common.goals import GoalSpec, goal_transition
from sb3_hier.experiments.evaluate import ABLATION_COLUMNS
from sb3_hier.experiments.train import train

UMAZE = "sb3_hier/PointUMaze-v0"
HORIZON = 30
C = 5  # manager_period of every model here
DIMS = np.array([0, 1])


# ---- a U-maze model, and a recorder of what the worker is given ------------------------------------------------------


@pytest.fixture(scope="module")
def umaze_model():
    env = gym.make(UMAZE, horizon=HORIZON)
    model = HierarchicalSAC("MlpPolicy", env, learning_starts=100, batch_size=16, buffer_size=1_000, manager_period=C,
                            policy_kwargs=dict(net_arch=[16, 16]), manager_kwargs=dict(batch_size=8, buffer_size=500),
                            seed=0)  # fmt: skip
    model.learn(300)
    return model


class Recorder(gym.Wrapper):
    """The observations of every episode: the reset observation, then one per step."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.episodes: list[list[np.ndarray]] = []

    def reset(self, **kwargs: Any):
        obs, info = self.env.reset(**kwargs)
        self.episodes.append([np.array(obs, dtype=np.float32)])
        return obs, info

    def step(self, action):
        obs, *rest = self.env.step(action)
        self.episodes[-1].append(np.array(obs, dtype=np.float32))
        return (obs, *rest)


def spy_worker(monkeypatch, policy) -> list[np.ndarray]:
    """Record the goal part of every worker input (the worker still acts)."""
    goals: list[np.ndarray] = []
    own = policy.worker_action

    def worker_action(obs, goal, deterministic=False):
        goals.append(goal.cpu().numpy()[0].copy())
        return own(obs, goal, deterministic)

    monkeypatch.setattr(policy, "worker_action", worker_action)
    return goals


def spy_manager(monkeypatch, policy) -> tuple[list[int], Any]:
    """Count the manager's decisions (the batch size of each call); returns the counts and the spy put in place."""
    calls: list[int] = []
    own = policy.manager_goal

    def manager_goal(obs, deterministic=False):
        calls.append(obs.shape[0])
        return own(obs, deterministic)

    monkeypatch.setattr(policy, "manager_goal", manager_goal)
    return calls, manager_goal


def per_episode(goals: list[np.ndarray], recorder: Recorder) -> list[np.ndarray]:
    """Split the worker's goals into episodes (one per step of each recorded episode)."""
    out, i = [], 0
    for ep in recorder.episodes:
        steps = len(ep) - 1
        out.append(np.stack(goals[i : i + steps]))
        i += steps
    assert i == len(goals)
    return out


def assert_follows_the_goal_transition(goals: np.ndarray, obs: list[np.ndarray]) -> None:
    """Between decisions (every C steps from the episode start) the goal is g' = s + g − s'."""
    for t in range(1, len(goals)):
        if t % C:
            expected = goal_transition(obs[t - 1], goals[t - 1], obs[t], DIMS)
            np.testing.assert_allclose(goals[t], expected, rtol=0, atol=1e-5, err_msg=f"step {t}")


def run_mode(monkeypatch, model, mode, episodes=2, seed=10_000, **kwargs):
    recorder = Recorder(gym.make(UMAZE, horizon=HORIZON))
    with monkeypatch.context() as m:
        goals = spy_worker(m, model.policy)
        rows = manager_ablation(model, recorder, episodes, seed=seed, modes=(mode,), **kwargs)
    return rows[0], per_episode(goals, recorder), recorder


def decisions(goals: np.ndarray) -> np.ndarray:
    return goals[::C]


# ---- (i) the modes, on the U-maze model ------------------------------------------------------------------------------


def test_zero_mode_gives_the_worker_the_goal_transition_of_a_zero_goal(monkeypatch, umaze_model):
    row, goals, rec = run_mode(monkeypatch, umaze_model, "zero")
    assert row["mode"] == "zero" and row["episodes"] == 2 and row["windows"] == 2 * math.ceil(HORIZON / C)
    for g, obs in zip(goals, rec.episodes):
        assert len(g) == HORIZON
        np.testing.assert_array_equal(decisions(g), 0.0)  # exactly zero at every decision
        assert_follows_the_goal_transition(g, obs)
        # g' of a zero goal: the start of the window minus where the point is now
        for t in range(len(g)):
            start = obs[t - t % C][DIMS]
            np.testing.assert_allclose(g[t], start - obs[t][DIMS], atol=1e-5)
        assert np.abs(g).max() > 0  # the point moved, so the held goal did change between decisions
    assert math.isnan(row["subgoal_remaining"])  # a zero goal asks for no change to measure progress on


def test_frozen_mode_re_issues_the_first_decision_every_period(monkeypatch, umaze_model):
    calls, manager_goal = spy_manager(monkeypatch, umaze_model.policy)
    row, frozen, rec = run_mode(monkeypatch, umaze_model, "frozen")
    assert calls == [1, 1]  # the manager decided once per episode
    _, full, _ = run_mode(monkeypatch, umaze_model, "manager")
    assert len(calls) == 2 + 2 * math.ceil(HORIZON / C)  # the full policy asks it at every decision
    for g, f, obs in zip(frozen, full, rec.episodes):
        first = decisions(g)[0]
        np.testing.assert_array_equal(first, decisions(f)[0])  # the manager's own first goal of the episode
        np.testing.assert_array_equal(decisions(g), np.broadcast_to(first, decisions(g).shape))
        assert_follows_the_goal_transition(g, obs)
        assert not np.allclose(decisions(f), first)  # the full policy changes its goal; the frozen one does not
    assert umaze_model.policy.manager_goal is manager_goal  # the spy is back after the ablation


def test_held_mode_keeps_the_first_target_for_the_whole_episode(monkeypatch, umaze_model):
    calls, manager_goal = spy_manager(monkeypatch, umaze_model.policy)
    row, held, rec = run_mode(monkeypatch, umaze_model, "held")
    assert calls == [1, 1] and row["mode"] == "held"
    _, frozen, _ = run_mode(monkeypatch, umaze_model, "frozen")
    for g, f, obs in zip(held, frozen, rec.episodes):
        target = obs[0][DIMS] + g[0]
        # at every step, decisions included, the worker is asked for the same absolute target
        np.testing.assert_allclose(np.stack(obs[:-1])[:, DIMS] + g, np.broadcast_to(target, g.shape), atol=1e-5)
        np.testing.assert_allclose(g[0], f[0], atol=1e-6)  # the manager's own first goal, as in "frozen"
        assert not np.allclose(decisions(g)[1:], decisions(f)[1:])  # "frozen" re-issues g_0, "held" keeps s_0 + g_0
    verdict_rows = [{"mode": "manager", "success_rate": 1.0}, {"mode": "held", "success_rate": 1.0},
                    {"mode": "zero", "success_rate": 0.0}]  # fmt: skip
    assert hierarchy_verdict(verdict_rows).used  # a held target is not an ablation of the goals


def test_random_mode_draws_reproducible_goals_from_the_goal_box(monkeypatch, umaze_model):
    half = umaze_model.policy.goal_box.half_range
    row, goals, rec = run_mode(monkeypatch, umaze_model, "random", episodes=3)
    again, goals_again, _ = run_mode(monkeypatch, umaze_model, "random", episodes=3)
    _, other_seed, _ = run_mode(monkeypatch, umaze_model, "random", episodes=3, seed=20_000)
    drawn = np.concatenate([decisions(g) for g in goals])
    assert np.all(np.abs(drawn) <= half) and len(np.unique(drawn, axis=0)) == len(drawn)
    assert drawn.std(axis=0).min() > 0.2 * half.min()  # spread over the box, not clustered at zero
    for g, obs in zip(goals, rec.episodes):
        assert_follows_the_goal_transition(g, obs)
    for a, b in zip(goals, goals_again):
        np.testing.assert_array_equal(a, b)
    assert again == row
    assert not np.allclose(decisions(other_seed[0]), decisions(goals[0]))
    # episode k's goals come from seed + k, not from a stream over the whole run
    _, shifted, _ = run_mode(monkeypatch, umaze_model, "random", episodes=1, seed=10_001)
    np.testing.assert_array_equal(decisions(shifted[0]), decisions(goals[1]))


def test_manager_mode_is_evaluate_success_on_the_same_episodes(umaze_model):
    env = gym.make(UMAZE, horizon=HORIZON)
    row = manager_ablation(umaze_model, env, 3, seed=123, modes=("manager",))[0]
    ref = evaluate_success(umaze_model, env, 3, seed=123)
    assert row["success_rate"] == ref["success_rate"] and row["mean_length"] == ref["mean_length"]
    assert row["mean_return"] == ref["mean_return"]
    rows = manager_ablation(umaze_model, env, 3, seed=123)
    assert [r["mode"] for r in rows] == list(DEFAULT_MODES)
    assert rows[0] == row
    assert len({r["mean_return"] for r in rows}) == 4  # the ablations change what the worker does
    assert all(r["tolerance"] == pytest.approx(umaze_model.subgoal_tolerance()) for r in rows)


def test_stochastic_runs_are_reproducible_and_leave_torch_alone(umaze_model):
    env = gym.make(UMAZE, horizon=HORIZON)
    before = th.random.get_rng_state()
    first = manager_ablation(umaze_model, env, 2, deterministic=False, modes=("manager", "frozen"))
    assert th.equal(th.random.get_rng_state(), before)
    assert manager_ablation(umaze_model, env, 2, deterministic=False, modes=("manager", "frozen")) == first
    deterministic = manager_ablation(umaze_model, env, 2, modes=("manager",))[0]
    assert first[0]["mean_return"] != deterministic["mean_return"] and first[0]["deterministic"] is False


def test_the_policy_is_restored_when_an_episode_fails(umaze_model):
    class Broken(gym.Wrapper):
        def step(self, action):
            raise RuntimeError("simulator crashed")

    with pytest.raises(RuntimeError, match="simulator crashed"):
        manager_ablation(umaze_model, Broken(gym.make(UMAZE)), 1, modes=("random",))
    assert "manager_goal" not in vars(umaze_model.policy)


def test_arguments_are_checked(umaze_model):
    env = gym.make(UMAZE, horizon=HORIZON)
    with pytest.raises(ValueError, match="n_episodes=0"):
        manager_ablation(umaze_model, env, 0)
    with pytest.raises(ValueError, match=r"modes=\['zero', 'hovering'\].*manager, zero, random, frozen"):
        manager_ablation(umaze_model, env, 1, modes=("zero", "hovering"))
    with pytest.raises(ValueError, match="every mode at most once"):
        manager_ablation(umaze_model, env, 1, modes=("zero", "zero"))
    with pytest.raises(TypeError, match=r"modes='zero'.*\('zero',\)"):
        manager_ablation(umaze_model, env, 1, modes="zero")
    with pytest.raises(ValueError, match="tolerance=-0.1"):
        manager_ablation(umaze_model, env, 1, tolerance=-0.1)
    with pytest.raises(TypeError, match="VecEnv"):
        manager_ablation(umaze_model, DummyVecEnv([lambda: gym.make(UMAZE)]), 1)
    assert manager_ablation(umaze_model, env, 1, modes=("zero",), tolerance=0.5)[0]["tolerance"] == 0.5


# ---- (i) attainment on a world whose outcome is known ----------------------------------------------------------------


class Plane(gym.Env):
    """A point on a plane that moves by the action (``still=True``: never moves); goal dims (x, y), range ±1.

    Success: x ≥ 0.9. ``dict_obs``: the same position as ``{"a_pos": xy, "b_spare": [0]}``.
    """

    def __init__(self, still: bool = False, horizon: int = 12, dict_obs: bool = False) -> None:
        self.still, self.horizon, self.dict_obs = still, horizon, dict_obs
        box = spaces.Box(-100.0, 100.0, (2,), dtype=np.float32)
        self.observation_space = spaces.Dict({"a_pos": box, "b_spare": spaces.Box(-1, 1, (1,))}) if dict_obs else box
        self.action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self.goal_spec = GoalSpec(dims=(0, 1), ranges=(1.0, 1.0), names=("x", "y"))
        self.pos = np.zeros(2, dtype=np.float32)

    def _obs(self):
        return {"a_pos": self.pos.copy(), "b_spare": np.zeros(1, dtype=np.float32)} if self.dict_obs else self.pos.copy()

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos, self.t = np.zeros(2, dtype=np.float32), 0
        return self._obs(), {}

    def step(self, action):
        if not self.still:
            self.pos = (self.pos + np.asarray(action, dtype=np.float32)).astype(np.float32)
        self.t += 1
        success = bool(self.pos[0] >= 0.9)
        return self._obs(), float(self.pos[0]), False, self.t >= self.horizon, {"is_success": success}


GOAL = th.tensor([[0.5, -0.25]])  # the scripted manager's sub-goal: ‖g‖ = 0.56 > ε = 0.1·√2


def scripted(monkeypatch, env: Plane):
    """A model on ``env`` whose worker steps straight onto its goal and whose manager always asks for GOAL."""
    kwargs = dict(goal_dims="a_pos", goal_range=1.0) if env.dict_obs else {}
    policy_name = "MultiInputPolicy" if env.dict_obs else "MlpPolicy"
    model = HierarchicalSAC(policy_name, env, manager_period=C, policy_kwargs=dict(net_arch=[8]), buffer_size=100,
                            manager_kwargs=dict(buffer_size=100), seed=0, **kwargs)  # fmt: skip
    monkeypatch.setattr(model.policy, "worker_action", lambda obs, goal, deterministic=False: goal.clamp(-1.0, 1.0))
    monkeypatch.setattr(model.policy, "manager_goal", lambda obs, deterministic=False: GOAL.expand(obs.shape[0], -1))
    return model


@pytest.mark.parametrize("dict_obs", [False, True])
def test_attainment_is_one_where_the_goal_is_always_reached(monkeypatch, dict_obs):
    env = Plane(dict_obs=dict_obs)
    rows = {r["mode"]: r for r in manager_ablation(scripted(monkeypatch, env), env, 3)}
    assert rows["manager"]["tolerance"] == pytest.approx(0.1 * math.sqrt(2))
    for mode, row in rows.items():
        assert row["windows"] == 3 * 3  # 12 steps: windows of 5, 5 and 2 steps
        assert row["subgoal_attainment"] == 1.0, mode
        if mode != "zero":
            assert row["subgoal_remaining"] == pytest.approx(0.0, abs=1e-5), mode
    assert math.isnan(rows["zero"]["subgoal_remaining"])
    # the manager's +0.5 in x per window reaches x = 0.9 by the second window; zero goals never leave the origin
    assert rows["manager"]["success_rate"] == rows["frozen"]["success_rate"] == 1.0
    assert rows["zero"]["success_rate"] == 0.0 and rows["zero"]["mean_return"] == 0.0
    assert rows["manager"]["mean_return"] == pytest.approx(sum(min(t // C + 1, 3) * 0.5 for t in range(12)))


def test_attainment_is_zero_where_the_state_never_moves(monkeypatch):
    env = Plane(still=True)
    model = scripted(monkeypatch, env)
    rows = {r["mode"]: r for r in manager_ablation(model, env, 3)}
    for mode in ("manager", "frozen"):
        assert rows[mode]["subgoal_attainment"] == 0.0 and rows[mode]["subgoal_remaining"] == pytest.approx(1.0)
    # random goals: only those asked within ε are "reached" by standing still, and nothing moved at all
    assert rows["random"]["subgoal_attainment"] < 0.2 and rows["random"]["subgoal_remaining"] == pytest.approx(1.0)
    assert rows["zero"]["subgoal_attainment"] == 1.0  # standing still is what a zero goal asks for
    assert all(r["success_rate"] == 0.0 for r in rows.values())
    # ε is the bound: just above ‖GOAL‖ = 0.559 every window counts as reached, just below none does
    assert manager_ablation(model, env, 1, modes=("manager",), tolerance=0.56)[0]["subgoal_attainment"] == 1.0
    assert manager_ablation(model, env, 1, modes=("manager",), tolerance=0.55)[0]["subgoal_attainment"] == 0.0


# ---- the verdict -------------------------------------------------------------------------------------------------------


def rows_of(**success: float) -> list[dict[str, Any]]:
    return [{"mode": m, "success_rate": s} for m, s in success.items()]


def test_verdict():
    used = hierarchy_verdict(rows_of(manager=0.9, zero=0.1, random=0.3, frozen=0.7))
    assert used.used and used.conclusive and used.best_ablation == "frozen" and used.margin == pytest.approx(0.2)
    assert "hierarchical" in used.message and "not hierarchical" not in used.message
    flat = hierarchy_verdict(rows_of(manager=0.9, zero=0.85, random=0.2, frozen=0.5))
    assert not flat.used and flat.conclusive and flat.best_ablation == "zero"
    assert "the worker succeeds without the manager" in flat.message and flat.message.endswith("not hierarchical")
    weak = hierarchy_verdict(rows_of(manager=0.1, zero=0.0))
    assert not weak.used and not weak.conclusive and weak.message.startswith("inconclusive")
    assert hierarchy_verdict(rows_of(manager=0.5, zero=0.35), threshold=0.1).used
    with pytest.raises(ValueError, match="needs the 'manager' row"):
        hierarchy_verdict(rows_of(zero=0.5, random=0.1))
    with pytest.raises(ValueError, match="needs the 'manager' row"):
        hierarchy_verdict(rows_of(manager=0.5))
    with pytest.raises(ValueError, match="threshold=0"):
        hierarchy_verdict(rows_of(manager=0.5, zero=0.1), threshold=0)


# ---- (ii) the CLI on a run folder, (iii) flat models refused ----------------------------------------------------------


@pytest.fixture(scope="module")
def umaze_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "hsac_0"
    hparams = ["policy_kwargs=dict(net_arch=[16, 16])", "learning_starts=50", "batch_size=16",
               "manager_kwargs.batch_size=8", f"manager_period={C}"]  # fmt: skip
    train("hsac", UMAZE, out, timesteps=150, hparams=hparams, env_kwargs={"horizon": HORIZON}, eval_freq=0,
          eval_episodes=1)  # fmt: skip
    return out


def test_cli_prints_the_table_and_writes_the_csv(umaze_run, tmp_path, capsys):
    assert main(["evaluate", str(umaze_run), "--manager-ablation", "--episodes", "2", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    header = next(line for line in printed.splitlines() if line.startswith("mode"))
    assert header.split() == ["mode", "success", "return", "attained", "remaining", "eps", "episodes"]
    assert any(line.startswith(("inconclusive", "the worker")) for line in printed.splitlines())
    with open(tmp_path / "manager_ablation.csv", newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
    columns = ["mode", "success_rate", "mean_return", "subgoal_attainment", "subgoal_remaining", "tolerance", "episodes",
               "deterministic"]  # fmt: skip
    assert reader.fieldnames == ABLATION_COLUMNS == columns
    assert [r["mode"] for r in rows] == list(DEFAULT_MODES)
    assert all(r["episodes"] == "2" and r["deterministic"] == "True" for r in rows)
    model = HierarchicalSAC.load(umaze_run / "model.zip")
    # the run's env kwargs (horizon 30): the manager row is evaluate_success on that env
    ref = evaluate_success(model, gym.make(UMAZE, horizon=HORIZON), 2, seed=10_000)
    assert float(rows[0]["mean_return"]) == pytest.approx(ref["mean_return"])
    assert float(rows[0]["tolerance"]) == pytest.approx(model.subgoal_tolerance())
    assert all(0.0 <= float(r["subgoal_attainment"]) <= 1.0 for r in rows)
    # a file name is taken as it is
    assert main(["evaluate", str(umaze_run), "--manager-ablation", "--episodes", "1", "--out", str(tmp_path / "a.csv")]) == 0
    assert (tmp_path / "a.csv").is_file()


def test_cli_refuses_perturbations_with_the_ablation(umaze_run, capsys):
    with pytest.raises(SystemExit):
        main(["evaluate", str(umaze_run), "--manager-ablation", "--noise", "0.1", "--episodes", "1"])
    assert "--manager-ablation evaluates the unperturbed env: drop --noise" in capsys.readouterr().err


def test_flat_models_are_refused(tmp_path, capsys):
    flat = SAC("MlpPolicy", gym.make(UMAZE), policy_kwargs=dict(net_arch=[8]), buffer_size=100)
    with pytest.raises(TypeError, match="a SAC has no manager"):
        manager_ablation(flat, gym.make(UMAZE), 1)
    flat.save(tmp_path / "sac.zip")
    with pytest.raises(SystemExit):
        main(["evaluate", str(tmp_path / "sac.zip"), "--algo", "sac", "--env", UMAZE, "--manager-ablation"])
    err = capsys.readouterr().err
    assert "--manager-ablation" in err and "SAC model, which has no manager" in err and "hsac or hddpg" in err


def test_format_ablation_marks_missing_remaining():
    row = dict(mode="zero", success_rate=0.5, mean_return=-1.0, subgoal_attainment=1.0, subgoal_remaining=math.nan,
               tolerance=0.85, episodes=4)  # fmt: skip
    assert format_ablation([row]).splitlines()[1].split() == ["zero", "0.50", "-1.00", "1.00", "-", "0.85", "4"]
