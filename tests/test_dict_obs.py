"""Dict (GoalEnv) observations: the flat layout, goal_dims="auto" -> achieved_goal, SB3's API on a Dict env, mazes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.common.spaces import FlatObservation
from sb3_hier.envs import SuccessInfo

ROOT = Path(__file__).resolve().parents[1]
TINY = dict(
    learning_starts=20,
    batch_size=8,
    buffer_size=2_000,
    manager_kwargs={"batch_size": 4, "buffer_size": 200},
    manager_period=3,
    policy_kwargs=dict(net_arch=[16]),
    seed=0,
)
START, TARGET = np.array([1.0, -2.0]), np.array([1.5, -2.0])


class ToyGoalEnv(gym.Env):
    """A 2-D point with Dict observations of known values (float64, as gymnasium-robotics returns them).

    ``observation`` = [t, 100 + x, 200 + y], ``achieved_goal`` = [x, y], ``desired_goal`` = the target. Given as a plain
    dict, gymnasium sorts the keys: flat layout achieved_goal 0-1, desired_goal 2-3, observation 4-6. Episodes end at
    the target (terminated) or after ``horizon`` steps (truncated); ``info["success"]`` as in gymnasium-robotics.
    """

    def __init__(self, horizon: int = 6) -> None:
        box = dict(low=-np.inf, high=np.inf, dtype=np.float64)
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(shape=(3,), **box),
                "achieved_goal": spaces.Box(shape=(2,), **box),
                "desired_goal": spaces.Box(shape=(2,), **box),
            }
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.horizon = horizon

    def _obs(self) -> dict[str, np.ndarray]:
        return {
            "observation": np.array([self.t, 100.0 + self.pos[0], 200.0 + self.pos[1]]),
            "achieved_goal": self.pos.copy(),
            "desired_goal": TARGET.copy(),
        }

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t, self.pos = 0, START.copy()
        return self._obs(), {}

    def step(self, action):
        self.t += 1
        self.pos = self.pos + 0.2 * np.clip(action, -1.0, 1.0)
        success = bool(np.linalg.norm(self.pos - TARGET) < 0.15)
        return self._obs(), float(success), success, self.t >= self.horizon, {"success": success}


def flat_of(obs: dict[str, np.ndarray]) -> np.ndarray:
    """The expected flat vector, written out by hand: achieved_goal, desired_goal, observation."""
    return np.concatenate([obs["achieved_goal"], obs["desired_goal"], obs["observation"]]).astype(np.float32)


# ---------------------------------------------------------------------------------------------- the flat layout
def test_flat_layout_follows_the_dict_space_order():
    env = ToyGoalEnv()
    flat = FlatObservation(env.observation_space)
    assert flat.keys == ["achieved_goal", "desired_goal", "observation"]
    assert flat.layout == {"achieved_goal": (0, 2), "desired_goal": (2, 4), "observation": (4, 7)}
    assert flat.describe() == "achieved_goal: 0-1, desired_goal: 2-3, observation: 4-6"
    np.testing.assert_array_equal(flat.key_indices("achieved_goal"), [0, 1])
    np.testing.assert_array_equal(flat.key_indices("observation"), [4, 5, 6])
    assert flat.space.shape == (7,) and flat.space.dtype == np.float32 and np.all(np.isinf(flat.space.low))

    obs, _ = env.reset()
    single = flat.flatten(obs)
    assert single.dtype == np.float32
    np.testing.assert_array_equal(single, [1.0, -2.0, 1.5, -2.0, 0.0, 101.0, 198.0])
    # it is gymnasium's own flattening of a Dict of Boxes
    np.testing.assert_array_equal(single, spaces.flatten(env.observation_space, obs).astype(np.float32))
    batch = {key: np.stack([value, value + 1]) for key, value in obs.items()}
    np.testing.assert_array_equal(flat.flatten(batch), np.stack([single, single + 1]))

    box = spaces.Box(-1, 1, shape=(3,))
    assert FlatObservation(box).space is box and not FlatObservation(box).is_dict
    with pytest.raises(KeyError, match="achieved_goal"):
        flat.key_indices("nope")


def test_flatten_refuses_malformed_observations():
    flat = FlatObservation(ToyGoalEnv().observation_space)
    obs, _ = ToyGoalEnv().reset()
    with pytest.raises(TypeError, match="dict"):
        flat.flatten(flat_of(obs))
    with pytest.raises(ValueError, match="desired_goal"):
        flat.flatten({k: v for k, v in obs.items() if k != "desired_goal"})
    with pytest.raises(ValueError, match="shape"):
        flat.flatten({**obs, "observation": np.zeros(4)})
    with pytest.raises(ValueError, match="batch size"):
        flat.flatten({**obs, "observation": np.zeros((2, 3))})


def test_auto_goal_dims_are_the_achieved_goal_entries():
    env = ToyGoalEnv()
    model = HierarchicalSAC("MultiInputPolicy", env, goal_range=0.5, **TINY)
    np.testing.assert_array_equal(model.goal_dims, [0, 1])
    assert model.observation_space == env.observation_space  # the env's Dict, for SB3's load()/set_env() checks
    assert model.policy.manager.observation_space.shape == (7,)
    assert model.replay_buffer.observations.shape[-1] == 7 + 2
    for goal_dims, expected in [("achieved_goal", [0, 1]), ("observation", [4, 5, 6]), ([5, 6], [5, 6])]:
        model = HierarchicalSAC("MultiInputPolicy", env, goal_dims=goal_dims, goal_range=0.5, **TINY)
        np.testing.assert_array_equal(model.goal_dims, expected)


def test_the_goal_equations_use_the_achieved_goal_entries():
    """With achieved_goal = [x, y] and observation = [t, 100 + x, 200 + y], a wrong mapping breaks these identities."""
    model = HierarchicalSAC("MultiInputPolicy", ToyGoalEnv(horizon=50), goal_range=0.5, **TINY).learn(30)
    buffer = model.replay_buffer
    obs, next_obs = buffer.observations[:30, 0], buffer.next_observations[:30, 0]
    np.testing.assert_allclose(obs[0, :7], [1.0, -2.0, 1.5, -2.0, 0.0, 101.0, 198.0])
    np.testing.assert_allclose(obs[:, 4], np.arange(30))  # the step counter sits at index 4
    np.testing.assert_allclose(obs[:, 5:7] - obs[:, 0:2], np.tile([100.0, 200.0], (30, 1)), atol=1e-4)
    goals, next_goals = obs[:, 7:], next_obs[:, 7:]
    np.testing.assert_allclose(next_goals, obs[:, 0:2] + goals - next_obs[:, 0:2], atol=1e-5)  # h(s, g, s')
    np.testing.assert_allclose(buffer.rewards[:30, 0], -np.linalg.norm(next_goals, axis=1), atol=1e-5)
    # the manager buffer holds the same flat observations
    manager = model.manager_buffer
    np.testing.assert_allclose(manager.observations[0], obs[0, :7])
    target = model.current_subgoals()["target"]
    np.testing.assert_allclose(target - model.current_subgoals()["relative"], model._last_obs["achieved_goal"], atol=1e-5)


# ---------------------------------------------------------------------------------------------- SB3's API
@pytest.mark.parametrize("algo", [HierarchicalSAC, HierarchicalDDPG])
def test_learn_save_load_predict_round_trip(algo, tmp_path):
    env = ToyGoalEnv()
    model = algo("MultiInputPolicy", env, goal_range=0.5, **TINY).learn(80)
    model.save(tmp_path / "model")
    loaded = algo.load(tmp_path / "model", env=env)
    assert loaded.observation_space == env.observation_space
    np.testing.assert_array_equal(loaded.goal_dims, [0, 1])

    # the same actions and states along a whole episode, carrying the state through predict
    obs, _ = env.reset(seed=3)
    state_a = state_b = None
    start = np.array([True])
    for _ in range(5):
        acted_on = obs
        action_a, state_a = model.predict(obs, state=state_a, episode_start=start, deterministic=True)
        action_b, state_b = loaded.predict(obs, state=state_b, episode_start=start, deterministic=True)
        np.testing.assert_array_equal(action_a, action_b)
        for a, b in zip(state_a, state_b):
            np.testing.assert_array_equal(a, b)
        assert action_a.shape == (2,)
        obs, *_ = env.step(action_a)
        start = np.array([False])
    np.testing.assert_allclose(state_a[0], [acted_on["achieved_goal"]], rtol=1e-6)  # the state's goal dims

    loaded.learn(30, reset_num_timesteps=False)  # and it trains on after loading
    mean, _ = evaluate_policy(loaded, loaded.get_env(), n_eval_episodes=2)
    assert np.isfinite(mean)


def test_predict_state_holds_the_achieved_goal():
    env = ToyGoalEnv()
    model = HierarchicalSAC("MultiInputPolicy", env, goal_range=0.5, **TINY)
    obs, _ = env.reset()
    _, state = model.predict(obs, episode_start=np.array([True]), deterministic=True)
    np.testing.assert_allclose(state[0], [START])  # the previous goal-dim observation = achieved_goal
    np.testing.assert_allclose(model.policy.subgoal_from_state(state)["target"], START + state[1])


def test_batched_predict_on_a_vec_env_matches_single_predictions():
    venv = DummyVecEnv([lambda: ToyGoalEnv(), lambda: ToyGoalEnv(horizon=4)])
    model = HierarchicalSAC("MultiInputPolicy", venv, goal_range=0.5, **TINY).learn(40)
    obs = venv.reset()
    obs["achieved_goal"][1] += 0.3  # make the two rows differ
    actions, state = model.predict(obs, episode_start=np.ones(2, dtype=bool), deterministic=True)
    assert actions.shape == (2, 2) and state[1].shape == (2, 2)
    for i in range(2):
        single, _ = model.predict({k: v[i] for k, v in obs.items()}, episode_start=np.array([True]), deterministic=True)
        np.testing.assert_allclose(actions[i], single, atol=1e-5)  # float32 batch rounding
    # SB3's tensor path (obs_to_tensor makes a dict of tensors) gives the same actions
    obs_tensor, _ = model.policy.obs_to_tensor(obs)
    flat_tensor = th.as_tensor(model.policy.flat_observation.flatten(obs))
    with th.no_grad():
        th.testing.assert_close(model.policy._predict(obs_tensor, True), model.policy._predict(flat_tensor, True))


def test_subproc_vec_env_with_two_envs():
    venv = SubprocVecEnv([lambda: Monitor(ToyGoalEnv()), lambda: Monitor(ToyGoalEnv(horizon=4))], start_method="fork")
    try:
        model = HierarchicalDDPG("MultiInputPolicy", venv, goal_range=0.5, **TINY).learn(60)
        assert model.num_timesteps == 60 and model.manager_buffer.size() > 0
        mean, _ = evaluate_policy(model, venv, n_eval_episodes=2)
        assert np.isfinite(mean)
    finally:
        venv.close()


def test_terminal_observations_are_flattened():
    """At an episode end the next observation stored is the terminal one (t = horizon), not the reset one (t = 0)."""
    horizon = 5
    venv = DummyVecEnv([lambda: ToyGoalEnv(horizon=horizon), lambda: ToyGoalEnv(horizon=horizon)])
    # dones kept for the check
    kwargs = {**TINY, "learning_starts": 100, "worker_kwargs": {"bootstraps_through_termination": False}}
    model = HierarchicalSAC("MultiInputPolicy", venv, goal_range=0.5, **kwargs).learn(24)
    buffer = model.replay_buffer
    t, next_t = buffer.observations[:12, :, 4], buffer.next_observations[:12, :, 4]
    dones = buffer.dones[:12].astype(bool)
    assert dones.any() and not dones.all()
    np.testing.assert_array_equal(next_t, t + 1)  # holds at episode ends too: terminal t, not the reset's 0
    assert np.all(next_t[dones] <= horizon) and np.all(t[dones] < horizon)
    ended = model.manager_buffer.dones[: model.manager_buffer.size()].astype(bool)
    assert ended.any()
    next_t_manager = model.manager_buffer.next_observations[: model.manager_buffer.size(), 4]
    assert np.all(next_t_manager[ended] > 0)


def test_replay_buffers_round_trip(tmp_path):
    env = ToyGoalEnv()
    model = HierarchicalSAC("MultiInputPolicy", env, goal_range=0.5, **TINY).learn(40)
    model.save_replay_buffer(tmp_path / "buffers")
    other = HierarchicalSAC("MultiInputPolicy", env, goal_range=0.5, **TINY)
    other.load_replay_buffer(tmp_path / "buffers")
    np.testing.assert_array_equal(other.replay_buffer.observations, model.replay_buffer.observations)
    assert other.manager_buffer.size() == model.manager_buffer.size()
    other.learn(20, reset_num_timesteps=False)

    box_env = gym.make("sb3_hier/PointMass-v0")
    with pytest.raises(ValueError, match=r"written for \{'obs_dim': 7.*needs \{'obs_dim': 6"):
        HierarchicalSAC("MlpPolicy", box_env, **{**TINY, "manager_period": 3}).load_replay_buffer(tmp_path / "buffers")


def test_success_info_feeds_sb3_success_rate_and_evaluate_success():
    env = SuccessInfo(ToyGoalEnv(horizon=3))
    env.reset()
    info = env.step(np.zeros(2))[-1]
    assert info["is_success"] is False and info["success"] is False
    model = HierarchicalSAC("MultiInputPolicy", env, goal_range=0.5, **TINY).learn(12)
    assert len(model.ep_success_buffer) >= 3  # SB3's rollout/success_rate reads info["is_success"]
    result = evaluate_success(model, env, n_episodes=2)
    assert 0.0 <= result["success_rate"] <= 1.0 and result["mean_length"] <= 3


def test_success_info_wrapper():
    class Reporting(gym.Env):
        observation_space = spaces.Box(-1, 1, shape=(1,))
        action_space = spaces.Box(-1, 1, shape=(1,))

        def __init__(self, info):
            self.info = info

        def reset(self, *, seed=None, options=None):
            return np.zeros(1, dtype=np.float32), {}

        def step(self, action):
            return np.zeros(1, dtype=np.float32), 0.0, False, False, dict(self.info)

    def step_info(env):
        env.reset()
        return env.step(np.zeros(1))[-1]

    assert step_info(SuccessInfo(Reporting({"success": 1.0}))) == {"success": 1.0, "is_success": True}
    assert step_info(SuccessInfo(Reporting({"success": True, "is_success": False})))["is_success"] is False
    assert step_info(SuccessInfo(Reporting({}))) == {}
    assert step_info(SuccessInfo(Reporting({"solved": False}), source_key="solved"))["is_success"] is False
    with pytest.raises(TypeError, match="source_key"):
        SuccessInfo(Reporting({}), source_key="")


# ---------------------------------------------------------------------------------------------- errors
def _env_with(observation_space: spaces.Space) -> gym.Env:
    class Env(gym.Env):
        action_space = spaces.Box(-1, 1, shape=(2,))

    env = Env()
    env.observation_space = observation_space
    return env


@pytest.mark.parametrize(
    "observation_space, words",
    [
        (spaces.Dict({"a": spaces.Box(-1, 1, shape=(2,)), "b": spaces.Discrete(3)}), r"observation_space\['b'\].*1-D"),
        (spaces.Dict({"a": spaces.Dict({"b": spaces.Box(-1, 1, shape=(2,))})}), r"observation_space\['a'\].*nested Dict"),
        (spaces.Dict({"a": spaces.Box(-1, 1, shape=(2, 2))}), r"observation_space\['a'\].*1-D"),
        (spaces.Box(-1, 1, shape=(2, 2)), "1-D"),
        (spaces.Discrete(4), "Dict of 1-D Box"),
        (spaces.Dict({}), "empty"),
    ],
)
def test_unsupported_observation_spaces_are_refused(observation_space, words):
    for algo in (HierarchicalSAC, HierarchicalDDPG):
        with pytest.raises(TypeError, match=words):
            algo("MultiInputPolicy", _env_with(observation_space), goal_dims=[0], goal_range=1.0)


def test_configuration_errors_on_dict_envs():
    env = ToyGoalEnv()
    with pytest.raises(ValueError, match="MultiInputPolicy"):
        HierarchicalSAC("MlpPolicy", env, goal_range=0.5)
    with pytest.raises(ValueError, match="MultiInputPolicy"):
        HierarchicalDDPG("MlpPolicy", env, goal_range=0.5)
    with pytest.raises(ValueError, match=r"goal_dims='nope'.*achieved_goal"):
        HierarchicalSAC("MultiInputPolicy", env, goal_dims="nope", goal_range=0.5)
    with pytest.raises(ValueError, match=r"goal_dims=\[7\].*\[0, 6\]"):
        HierarchicalSAC("MultiInputPolicy", env, goal_dims=[7], goal_range=0.5)
    # no goal_spec: goal_range="auto" is inferred from the warm-up (not an error any more)
    assert HierarchicalSAC("MultiInputPolicy", env, **TINY).goal_box.pending
    no_achieved = _env_with(spaces.Dict({"pos": spaces.Box(-1, 1, shape=(2,)), "vel": spaces.Box(-1, 1, shape=(2,))}))
    with pytest.raises(ValueError, match=r"achieved_goal.*pos: 0-1, vel: 2-3"):
        HierarchicalSAC("MultiInputPolicy", no_achieved, goal_range=0.5)
    np.testing.assert_array_equal(
        HierarchicalSAC("MultiInputPolicy", no_achieved, goal_dims="pos", goal_range=0.5, **TINY).goal_dims, [0, 1]
    )


def test_goal_dims_mapping_names_indices_within_dict_entries(tmp_path):
    # FetchPush's gripper position is observation[0:3]: {"observation": [0, 1, 2]} without counting the flat layout
    env = _env_with(spaces.Dict({"pos": spaces.Box(-1, 1, shape=(2,)), "vel": spaces.Box(-1, 1, shape=(3,))}))
    for algo in (HierarchicalSAC, HierarchicalDDPG):
        model = algo("MultiInputPolicy", env, goal_dims={"vel": [2, 0]}, goal_range=0.5, **TINY)
        np.testing.assert_array_equal(model.goal_dims, [4, 2])
    # entries follow the flat vector's key order, whatever order the mapping is written in
    model = HierarchicalSAC("MultiInputPolicy", env, goal_dims={"vel": [1], "pos": [1]}, goal_range=0.5, **TINY)
    np.testing.assert_array_equal(model.goal_dims, [1, 3])
    model.save(tmp_path / "model.zip")
    np.testing.assert_array_equal(HierarchicalSAC.load(tmp_path / "model.zip", env=env).goal_dims, [1, 3])
    for goal_dims, words in [
        ({"acc": [0]}, r"\['acc'\].*pos: 0-1, vel: 2-4"),
        ({"vel": [3]}, r"goal_dims\['vel'\]=\[3\].*\[0, 2\]"),
        ({"vel": [-1]}, r"goal_dims\['vel'\]=\[-1\]"),
        ({"vel": []}, r"goal_dims\['vel'\].*non-empty"),
        ({"vel": [0.5]}, r"goal_dims\['vel'\].*integer"),
        ({}, r"goal_dims=\{\}.*\['pos', 'vel'\]"),
    ]:
        with pytest.raises(ValueError, match=words):
            HierarchicalSAC("MultiInputPolicy", env, goal_dims=goal_dims, goal_range=0.5, **TINY)
    box = _env_with(spaces.Box(-1, 1, shape=(4,)))
    with pytest.raises(ValueError, match=r"goal_dims=\{'obs': \[0\]\}.*Box of size 4"):
        HierarchicalSAC("MlpPolicy", box, goal_dims={"obs": [0]}, goal_range=0.5, **TINY)


def test_predict_refuses_wrong_inputs_on_a_dict_model():
    env = ToyGoalEnv()
    model = HierarchicalSAC("MultiInputPolicy", env, goal_range=0.5, **TINY)
    obs, info = env.reset()
    with pytest.raises(ValueError, match=r"\(obs, info\) tuple"):
        model.predict((obs, info))
    with pytest.raises(TypeError, match="dict"):
        model.predict(flat_of(obs))


def test_multi_input_policy_also_takes_a_box_env():
    model = HierarchicalSAC("MultiInputPolicy", "sb3_hier/PointMass-v0", **TINY).learn(30)
    obs = model.get_env().reset()
    assert model.predict(obs, deterministic=True)[0].shape == (1, 2)


def test_import_stays_light():
    code = "import sys, sb3_hier; print([m for m in ('gymnasium_robotics', 'mujoco') if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


# ---------------------------------------------------------------------------------------------- gymnasium-robotics
def test_point_maze_as_users_write_it(tmp_path):
    gymnasium_robotics = pytest.importorskip("gymnasium_robotics")
    gym.register_envs(gymnasium_robotics)
    env = gym.make("PointMaze_UMaze-v3", continuing_task=False)
    model = HierarchicalSAC("MultiInputPolicy", env, goal_range=4.0, **{**TINY, "learning_starts": 100})
    np.testing.assert_array_equal(model.goal_dims, FlatObservation(env.observation_space).key_indices("achieved_goal"))
    model.learn(300)
    model.save(tmp_path / "m")
    loaded = HierarchicalSAC.load(tmp_path / "m", env=env)
    obs, _ = env.reset(seed=0)
    action, state = loaded.predict(obs, episode_start=np.array([True]), deterministic=True)
    np.testing.assert_array_equal(action, model.predict(obs, episode_start=np.array([True]), deterministic=True)[0])
    assert env.action_space.contains(action.astype(env.action_space.dtype))
    np.testing.assert_allclose(state[0], [obs["achieved_goal"]], rtol=1e-6)


def test_registered_maze_ids():
    pytest.importorskip("gymnasium_robotics")
    env = gym.make("sb3_hier/PointMaze_UMaze-v3")
    try:
        assert env.unwrapped.continuing_task is False
        wrapper, found = env, False
        while isinstance(wrapper, gym.Wrapper):
            found = found or isinstance(wrapper, SuccessInfo)
            wrapper = wrapper.env
        assert found
        env.reset(seed=0)
        info = env.step(env.action_space.sample())[-1]
        assert info["is_success"] is bool(info["success"])
    finally:
        env.close()
    for env_id in ("sb3_hier/PointMaze_UMazeDense-v3", "sb3_hier/PointMaze_Medium-v3", "sb3_hier/PointMaze_MediumDense-v3"):
        assert gym.spec(env_id).kwargs["robotics_id"] == env_id.split("/")[1]
    ant = gym.make("sb3_hier/AntMaze_UMaze-v5")
    try:
        assert set(ant.observation_space.spaces) == {"achieved_goal", "desired_goal", "observation"}
    finally:
        ant.close()


def test_dense_mazes_run_to_their_time_limit_and_sparse_ones_end_at_the_goal():
    """With exp(-distance) paid at every step, ending the episode at the goal would make hovering beside it worth more."""
    pytest.importorskip("gymnasium_robotics")
    from sb3_hier.envs.robotics import make_robotics_env

    def ends_at_goal(env: gym.Env) -> bool:
        try:
            env.reset(seed=0)
            goal = env.unwrapped.goal
            return bool(env.unwrapped.compute_terminated(goal, goal, {}))
        finally:
            env.close()

    assert ends_at_goal(gym.make("sb3_hier/PointMaze_Medium-v3"))
    assert not ends_at_goal(gym.make("sb3_hier/PointMaze_MediumDense-v3"))
    assert not ends_at_goal(gym.make("sb3_hier/PointMaze_UMaze-v3", reward_type="dense"))
    assert ends_at_goal(gym.make("sb3_hier/PointMaze_UMazeDense-v3", continuing_task=False))  # the user's choice wins
    with pytest.raises(TypeError, match="continuing_task='no'"):
        make_robotics_env("PointMaze_UMaze-v3", continuing_task="no")


def test_registered_fetch_ids_are_gymnasium_robotics_own():
    pytest.importorskip("gymnasium_robotics")
    from sb3_hier.envs.robotics import make_robotics_env

    for env_id in ("sb3_hier/FetchPush-v4", "sb3_hier/FetchPickAndPlace-v4"):
        env = gym.make(env_id)
        try:
            obs, _ = env.reset(seed=0)
            assert obs["observation"].shape == (25,)
            steps = [env.step(env.action_space.sample()) for _ in range(50)]
            assert [step[2:4] for step in steps] == [(False, False)] * 49 + [(False, True)]  # truncated at 50 steps
            assert all("is_success" in step[-1] for step in steps)
        finally:
            env.close()
    with pytest.raises(ValueError, match="continuing_task=False: only the mazes"):
        make_robotics_env("FetchPush-v4", continuing_task=False)


def test_point_maze_with_only_the_policy_name_infers_dims_and_range():
    """A newcomer's call: the dict env, nothing else; goal_dims -> achieved_goal, goal_range inferred from warm-up."""
    pytest.importorskip("gymnasium_robotics")
    model = HierarchicalSAC(
        "MultiInputPolicy", "sb3_hier/PointMaze_UMaze-v3", policy_kwargs=dict(net_arch=[16]), batch_size=16, seed=0
    )
    assert model.goal_dims.tolist() == [0, 1] and model.goal_box.pending
    model.learn(model.learning_starts + 20)
    assert not model.goal_box.pending
    # PointMaze's ball moves at most 0.05 per step (its velocity is clipped at 5, dt 0.01): 0.5 per 10 steps, x2
    np.testing.assert_allclose(model.goal_range, [1.0, 1.0], atol=0.05)
