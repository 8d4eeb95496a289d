"""Bad env data stops training at once, naming the env, the step and the entries, before it reaches a buffer."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.validation import check_finite_rows


class _NaNOnce(gym.Wrapper):
    """Returns a NaN in the observation (or the reward) at one env step, as a buggy simulator would."""

    def __init__(self, env: gym.Env, at_step: int, where: str, index: int = 1) -> None:
        super().__init__(env)
        self.at_step, self.where, self.index, self.steps = at_step, where, index, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        if self.steps == self.at_step:
            if self.where == "obs":
                obs = np.array(obs, dtype=np.float32)
                obs[self.index] = np.nan
            else:
                reward = float("nan")
        return obs, reward, terminated, truncated, info


def _vec_env(where: str, bad_env: int = 0, n_envs: int = 2) -> DummyVecEnv:
    def make(i: int):
        return lambda: _NaNOnce(gym.make("sb3_hier/PointMass-v0"), at_step=30 if i == bad_env else 10**9, where=where)

    return DummyVecEnv([make(i) for i in range(n_envs)])


@pytest.mark.parametrize("algo", [HierarchicalSAC, HierarchicalDDPG])
def test_a_nan_observation_stops_learning_naming_env_step_and_entries(algo, tiny_kwargs):
    model = algo("MlpPolicy", _vec_env("obs", bad_env=1), **{**tiny_kwargs, "learning_starts": 10})
    with pytest.raises(ValueError, match=r"env 1 gave a non-finite observation at num_timesteps=60: entries \[1\] = \[nan\]"):
        model.learn(200)
    # nothing of the bad step was stored: every stored worker input is finite
    stored = model.replay_buffer.observations[: model.replay_buffer.pos]
    assert np.isfinite(stored).all() and np.isfinite(model.replay_buffer.next_observations[: model.replay_buffer.pos]).all()


def test_a_nan_reward_stops_learning_before_it_is_stored(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", _vec_env("reward"), **{**tiny_kwargs, "learning_starts": 10})
    with pytest.raises(ValueError, match=r"env 0 gave a non-finite reward at num_timesteps=60: entries \[0\] = \[nan\]"):
        model.learn(200)
    assert np.isfinite(model.replay_buffer.rewards[: model.replay_buffer.pos]).all()
    assert np.isfinite(model.manager_buffer.rewards[: model.manager_buffer.size()]).all()


def test_a_diverged_manager_is_named_when_it_emits_a_nan_sub_goal(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", **{**tiny_kwargs, "learning_starts": 20})
    model.learn(30)  # past the warm-up: the manager's own goals from now on
    with th.no_grad():
        model.policy.manager.actor.mu.bias.fill_(float("nan"))
    message = r"non-finite sub-goal from the manager at num_timesteps=\d+: entries \[0, 1\].*learning rate"
    with pytest.raises(ValueError, match=message):
        model.learn(100, reset_num_timesteps=False)


def test_check_finite_rows_names_the_first_bad_row_and_passes_finite_data():
    check_finite_rows("observation", np.zeros((3, 4)), step=7)  # finite: silent
    values = np.zeros((3, 4))
    values[2, [0, 3]] = [np.inf, np.nan]
    message = r"env 2 gave a non-finite observation at num_timesteps=7: entries \[0, 3\] = \[inf, nan\]"
    with pytest.raises(ValueError, match=message):
        check_finite_rows("observation", values, step=7)
    with pytest.raises(ValueError, match=r"env 5 gave"):  # rows mapped to their env index
        check_finite_rows("sub-goal", values[1:], step=7, rows=np.array([4, 5]))
