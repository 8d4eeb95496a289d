"""The HIRO levers, each pinned so that the test fails on the behaviour before it: worker bootstrapping through env
termination, the manager's clock shared by training and predict, the manager's own α learning rate and bound, the
health signal, goal_range="auto" inference and random sub-goal steps."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.logger import configure

from sb3_hier import HierarchicalSAC


class LineEnv(gym.Env):
    """obs = [x, t]; x moves by the action; the episode *terminates* after ``length`` steps (a real terminal)."""

    def __init__(self, length: int = 7) -> None:
        self.observation_space = spaces.Box(-100, 100, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Box(-1, 1, shape=(1,), dtype=np.float32)
        self.length = length
        self.goal_spec = {"dims": (0,), "ranges": (1.0,)}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._x, self._t = 0.0, 0
        return np.array([self._x, self._t], dtype=np.float32), {}

    def step(self, action):
        self._x += float(action[0])
        self._t += 1
        obs = np.array([self._x, self._t], dtype=np.float32)
        return obs, 0.0, self._t >= self.length, False, {}


@pytest.mark.parametrize("bootstrap", [False, True])
def test_worker_bootstraps_through_env_termination_only_when_asked(tiny_kwargs, bootstrap):
    model = HierarchicalSAC(
        "MlpPolicy",
        LineEnv(),
        worker_kwargs={"bootstraps_through_termination": bootstrap},
        **{**tiny_kwargs, "learning_starts": 100},
    )
    model.learn(35)  # 5 episodes of 7 steps, each ending in a real termination
    worker_dones = model.replay_buffer.dones[:35, 0]
    assert worker_dones.sum() == (0 if bootstrap else 5)
    # the manager still sees the env's termination either way
    manager = model.manager_buffer.get(np.arange(model.manager_buffer.size()))
    assert float(manager.dones.sum()) == 5


@pytest.mark.parametrize("manager_period, expected", [(50, [7] * 3), (2, [2, 2, 2, 1] * 3), (4, [4, 3] * 3)])
def test_training_and_predict_share_the_managers_clock(tiny_kwargs, manager_period, expected):
    """With the same (stubbed) manager and worker, training's segments and predict's goal changes coincide: every c
    steps and at every episode start (episodes terminate after 7 steps), whether the sub-goal is reached or not."""
    kwargs = {**tiny_kwargs, "manager_period": manager_period, "learning_starts": 0, "gradient_steps": 0}
    model = HierarchicalSAC("MlpPolicy", LineEnv(length=7), **kwargs)
    # goal +0.9 in x, 0.25 per step: the sub-goal is (nearly) reached after 3-4 steps, which changes nothing
    model.policy.manager_goal = lambda obs, deterministic=False: th.full((len(obs), 1), 0.9)
    model.policy.worker_action = lambda obs, goal, deterministic=False: th.full((len(obs), 1), 0.25)
    model.learn(21)
    training = model.manager_buffer.segment_lengths[: model.manager_buffer.size()].tolist()

    env = LineEnv(length=7)
    obs, _ = env.reset()
    state, episode_start, steps = None, np.array([True]), []
    for _ in range(21):
        action, state = model.predict(obs[None], state, episode_start)
        steps.append(int(state.steps_since_decision[0]))
        obs, _, terminated, truncated, _ = env.step(action[0])
        episode_start = np.array([terminated or truncated])
        if terminated or truncated:
            obs, _ = env.reset()
    # a segment ends where the next step starts a new goal (steps since the decision back to 1), or at the end
    ends = [i for i in range(1, len(steps)) if steps[i] == 1] + [len(steps)]
    acting = [steps[end - 1] for end in ends]
    assert training == acting == expected


def test_segments_are_c_steps_in_long_episodes(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", LineEnv(length=1000), **{**tiny_kwargs, "manager_period": 5})
    model.learn(100)
    assert set(model.manager_buffer.segment_lengths[: model.manager_buffer.size()].tolist()) == {5}


def _manager(tiny_kwargs, **options):
    """``manager_kwargs`` of the tiny fixture with ``options`` merged in."""
    return {**tiny_kwargs, "manager_kwargs": {**tiny_kwargs["manager_kwargs"], **options}}


def test_manager_entropy_coefficient_has_its_own_learning_rate(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", LineEnv(), **_manager(tiny_kwargs, ent_coef_learning_rate=1e-2))
    assert model.policy.manager_ent_coef.optimizer.param_groups[0]["lr"] == 1e-2
    assert model.policy.manager.actor.optimizer.param_groups[0]["lr"] == 3e-4
    default = HierarchicalSAC("MlpPolicy", LineEnv(), **tiny_kwargs)
    assert default.policy.manager_ent_coef.optimizer.param_groups[0]["lr"] == 3e-3
    follows = HierarchicalSAC("MlpPolicy", LineEnv(), **_manager(tiny_kwargs, ent_coef_learning_rate=None))
    assert follows.policy.manager_ent_coef.optimizer.param_groups[0]["lr"] == 3e-4  # None: the manager's lr
    own_lr = HierarchicalSAC("MlpPolicy", LineEnv(), **_manager(tiny_kwargs, ent_coef_learning_rate=None, learning_rate=1e-3))
    assert own_lr.policy.manager_ent_coef.optimizer.param_groups[0]["lr"] == 1e-3  # the manager's, not the worker's
    with pytest.raises(ValueError, match=r"manager_kwargs\['ent_coef_learning_rate'\]=0.0"):
        HierarchicalSAC("MlpPolicy", LineEnv(), manager_kwargs={"ent_coef_learning_rate": 0.0})


def test_manager_entropy_coefficient_bound_reaches_the_policy_and_survives_load(tiny_kwargs, tmp_path):
    model = HierarchicalSAC("MlpPolicy", LineEnv(), **_manager(tiny_kwargs, ent_coef_max=0.15))
    assert model.policy.manager_ent_coef.max_log_value == pytest.approx(np.log(0.15))
    model.learn(60)
    model.save(tmp_path / "m")
    loaded = HierarchicalSAC.load(tmp_path / "m", env=LineEnv())
    assert loaded.manager_config.ent_coef_max == 0.15 and loaded.manager_kwargs["ent_coef_max"] == 0.15
    assert loaded.policy.manager_ent_coef.max_log_value == pytest.approx(np.log(0.15))
    assert HierarchicalSAC("MlpPolicy", LineEnv(), **tiny_kwargs).policy.manager_ent_coef.max_log_value is None
    with pytest.raises(ValueError, match=r"manager_kwargs\['ent_coef_max'\]=-1.0"):
        HierarchicalSAC("MlpPolicy", LineEnv(), manager_kwargs={"ent_coef_max": -1.0})
    with pytest.raises(ValueError, match="bounds a learned α"):
        HierarchicalSAC("MlpPolicy", LineEnv(), manager_kwargs={"ent_coef": 0.2, "ent_coef_max": 0.5})


def test_subgoal_remaining_is_the_missing_fraction_of_the_asked_change(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", LineEnv(length=1000), **{**tiny_kwargs, "learning_starts": 10_000})
    model.set_logger(configure(None, ["csv"]))
    model.learn(100)
    data = model.manager_buffer.get(np.arange(model.manager_buffer.size()))
    asked = data.goals[:, 0].abs().numpy()
    left = (data.observations[:, 0] + data.goals[:, 0] - data.next_observations[:, 0]).abs().numpy()
    keep = asked > model.subgoal_tolerance()
    assert keep.any() and not keep.all()  # both kinds of goals occur: the small ones are skipped
    expected = np.mean(left[keep] / asked[keep])
    assert np.mean(list(model._subgoal_remaining_buffer)) == pytest.approx(expected, rel=1e-4)


class NoSpecLine(LineEnv):
    """LineEnv without a goal_spec, moving 0.5 per unit action: goal_range='auto' must be inferred."""

    def __init__(self, length: int = 1000) -> None:
        super().__init__(length)
        del self.goal_spec

    def step(self, action):
        return super().step(0.5 * np.asarray(action))


def test_infer_goal_range_is_the_quantile_of_the_change_and_refuses_still_dims():
    from sb3_hier.common.goals import infer_goal_range

    changes = np.stack([np.linspace(-2, 2, 101), np.linspace(0, 0.5, 101)], axis=1)
    np.testing.assert_allclose(infer_goal_range(changes, quantile=1.0, factor=1.0), [2.0, 0.5], rtol=1e-6)
    np.testing.assert_allclose(infer_goal_range(changes, quantile=0.5, factor=1.0), [1.0, 0.25], rtol=1e-2)
    np.testing.assert_allclose(infer_goal_range(changes, quantile=1.0), [4.0, 1.0], rtol=1e-6)  # twice the reach
    with pytest.raises(ValueError, match="did not move"):
        infer_goal_range(np.zeros((10, 2)))


def test_goal_range_auto_without_spec_is_inferred_from_committed_warmup_actions(tiny_kwargs, tmp_path):
    kwargs = {**tiny_kwargs, "learning_starts": 20}
    model = HierarchicalSAC("MlpPolicy", NoSpecLine(), goal_dims=[0], **kwargs)  # goal_range defaults to "auto"
    box = model.goal_box
    assert box.pending and box.half_range.tolist() == [1.0]  # unit half-widths until measured
    assert model.policy.goal_box is box  # one goal box, owned with the algorithm
    assert model.policy.goal_range_t.tolist() == [1.0]  # (the policy's tensor of the pending range is made here)
    assert model.learning_starts == model.GOAL_RANGE_WARMUP_SEGMENTS * model.manager_period  # warm-up extended
    model.learn(model.learning_starts + 10)
    assert not box.pending
    # the measured range was applied to the same object, so the policy sees it, not a copy of the pending one
    assert model.goal_box is box and model.policy.goal_box is box
    buf = model.manager_buffer
    warm = np.arange(model.GOAL_RANGE_WARMUP_SEGMENTS)
    # each warm-up segment held one action for its c steps
    acts = buf.segment_actions[warm]
    np.testing.assert_allclose(acts, np.repeat(acts[:, :1], model.manager_period, axis=1))
    changes = buf.next_observations[warm, :1] - buf.observations[warm, :1]
    expected = 2.0 * np.quantile(np.abs(changes), 0.99, axis=0)
    np.testing.assert_allclose(model.goal_range, expected, rtol=1e-5)
    np.testing.assert_allclose(box.half_range, expected, rtol=1e-5)
    # a held action of at most 1 moves x by at most 0.5 per step: the range is twice what c steps can reach
    reach = 0.5 * model.manager_period
    assert 2 * 0.8 * reach < model.goal_range[0] <= 2 * reach + 1e-5
    np.testing.assert_allclose(model.policy.goal_range_t.numpy(), expected, rtol=1e-5)
    assert model.subgoal_tolerance() == pytest.approx(0.1 * float(expected[0]), rel=1e-5)
    model.save(tmp_path / "m")
    loaded = HierarchicalSAC.load(tmp_path / "m", env=NoSpecLine())
    assert not loaded.goal_box.pending
    assert loaded.policy.goal_box is loaded.goal_box
    np.testing.assert_allclose(loaded.goal_range, expected, rtol=1e-5)
    np.testing.assert_allclose(loaded.policy.goal_range_t.numpy(), expected, rtol=1e-5)
    assert loaded.learning_starts == model.learning_starts


def test_goal_range_from_the_spec_is_not_inferred(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", LineEnv(), **tiny_kwargs)
    assert not model.goal_box.pending and model.goal_range.tolist() == [1.0]
    assert model.policy.goal_box is model.goal_box
    assert model.learning_starts == tiny_kwargs["learning_starts"]


def test_random_subgoal_steps_keep_the_manager_uniform_while_both_levels_train(tiny_kwargs, monkeypatch):
    kwargs = {**tiny_kwargs, "learning_starts": 50}
    model = HierarchicalSAC("MlpPolicy", LineEnv(length=1000), **_manager(kwargs, random_subgoal_steps=150))
    calls = []
    original = model.policy.manager_goal
    monkeypatch.setattr(model.policy, "manager_goal", lambda *a, **k: calls.append(model.num_timesteps) or original(*a, **k))
    model.learn(150)
    assert calls == []  # no manager decision before random_subgoal_steps
    assert model._n_updates > 0 and model._n_manager_updates > 0  # but both levels trained from learning_starts
    model.learn(50, reset_num_timesteps=False)
    assert calls and min(calls) >= 150
    with pytest.raises(ValueError, match=r"manager_kwargs\['random_subgoal_steps'\]=-1"):
        HierarchicalSAC("MlpPolicy", LineEnv(), manager_kwargs={"random_subgoal_steps": -1})
