"""The relabeling's closed-form log-likelihood is SB3's tanh-Gaussian ``log_prob``, number for number."""

import gymnasium as gym
import pytest
import torch as th
from stable_baselines3 import SAC

from sb3_hier.common.log_likelihood import _CHUNK, plain_relu_layers, squashed_gaussian_log_prob


def _sb3_log_prob(actor, obs, actions):
    mean, log_std, kwargs = actor.get_action_dist_params(obs)
    return actor.action_dist.proba_distribution(mean, log_std, **kwargs).log_prob(actions)


@pytest.mark.parametrize("rows", [7, _CHUNK + 13])  # one chunk and several
@pytest.mark.parametrize("activation", [th.nn.ReLU, th.nn.Tanh])
def test_equals_sb3_log_prob_including_actions_at_the_bounds(rows, activation):
    model = SAC(
        "MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs={"net_arch": [32, 32], "activation_fn": activation}, seed=0
    )
    actor = model.policy.actor
    # the written-out pass serves plain ReLU actors; others take SB3's distribution
    assert (plain_relu_layers(actor) is not None) == (activation is th.nn.ReLU)
    g = th.Generator().manual_seed(0)
    obs = th.randn(rows, 3, generator=g)
    actions = th.rand(rows, 1, generator=g) * 2 - 1
    actions[:3] = th.tensor([[1.0], [-1.0], [0.0]])  # stored actions at the bounds stay finite, as in SB3
    with th.no_grad():
        expected = _sb3_log_prob(actor, obs, actions)
    got = squashed_gaussian_log_prob(actor, obs, actions)
    assert got.shape == (rows,) and th.isfinite(got).all()
    th.testing.assert_close(got, expected, rtol=1e-5, atol=1e-5)


def test_gsde_actors_take_sb3_distribution():
    model = SAC("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs={"net_arch": [8]}, use_sde=True, seed=0)
    obs, actions = th.randn(5, 3), th.rand(5, 1) * 2 - 1
    with th.no_grad():
        th.testing.assert_close(
            squashed_gaussian_log_prob(model.policy.actor, obs, actions), _sb3_log_prob(model.policy.actor, obs, actions)
        )
