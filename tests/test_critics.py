"""Each fused piece against the straightforward version: same weights in → same outputs and gradients out."""

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.logger import configure

from sb3_hier.common.critics import EnsembleCritic, FusedCriticSACPolicy
from sb3_hier.common.updates import EntropyCoefficient, sac_update


@pytest.mark.parametrize("n_critics", [1, 2, 3])
def test_ensemble_critic_matches_sb3_critic(n_critics):
    sac = SAC("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs={"net_arch": [32, 16], "n_critics": n_critics}, seed=0)
    critic = sac.policy.critic
    ensemble = EnsembleCritic.from_continuous_critic(critic, [32, 16], features_dim=3)
    obs = th.randn(64, 3)
    actions = (th.rand(64, 1) * 2 - 1).requires_grad_(True)
    actions_e = actions.detach().clone().requires_grad_(True)
    q_ref = critic(obs, actions)
    q_new = ensemble(obs, actions_e)
    assert len(q_new) == n_critics
    for a, b in zip(q_ref, q_new):
        th.testing.assert_close(a, b, rtol=1e-5, atol=1e-6)
    th.testing.assert_close(critic.q1_forward(obs, actions), ensemble.q1_forward(obs, actions_e), rtol=1e-5, atol=1e-6)
    # gradients w.r.t. the weights and the actions are the same
    loss_ref = sum((q**2).mean() for q in q_ref) + sum(q.sum() for q in critic(obs, actions))
    loss_new = sum((q**2).mean() for q in q_new) + sum(q.sum() for q in ensemble(obs, actions_e))
    loss_ref.backward()
    loss_new.backward()
    th.testing.assert_close(actions.grad, actions_e.grad, rtol=1e-5, atol=1e-6)
    linears = [[m for m in q if isinstance(m, th.nn.Linear)] for q in critic.q_networks]
    for i, (w, b) in enumerate(zip(ensemble.weights, ensemble.biases)):
        for k in range(n_critics):
            th.testing.assert_close(w.grad[k], linears[k][i].weight.grad.T, rtol=1e-5, atol=1e-6)
            th.testing.assert_close(b.grad[k, 0], linears[k][i].bias.grad, rtol=1e-5, atol=1e-6)


def test_ensemble_members_are_initialised_independently_like_linear():
    th.manual_seed(0)
    ens = EnsembleCritic(gym.spaces.Box(-1, 1, (10,)), gym.spaces.Box(-1, 1, (2,)), [256, 256], th.nn.Flatten(), 10)
    w = ens.weights[1].detach()
    assert not th.allclose(w[0], w[1])
    bound = 1 / np.sqrt(256)  # nn.Linear's kaiming-uniform bound for fan_in 256
    assert w.abs().max() <= bound + 1e-6 and w.abs().max() > 0.9 * bound


def test_sac_update_with_fused_critic_equals_sb3_sac_train():
    env = gym.make("Pendulum-v1")
    sac = SAC("MlpPolicy", env, policy_kwargs={"net_arch": [32, 32]}, ent_coef="auto", seed=0)
    rng = np.random.default_rng(0)
    for _ in range(100):
        sac.replay_buffer.add(
            rng.normal(size=(1, 3)),
            rng.normal(size=(1, 3)),
            rng.uniform(-1, 1, (1, 1)),
            rng.normal(size=1),
            rng.random(1) < 0.1,
            [{}],
        )
    sac.set_logger(configure(None, []))
    fused = FusedCriticSACPolicy(env.observation_space, env.action_space, sac.lr_schedule, net_arch=[32, 32])
    fused.actor.load_state_dict(sac.policy.actor.state_dict())
    for name in ("critic", "critic_target"):
        getattr(fused, name).load_state_dict(
            EnsembleCritic.from_continuous_critic(getattr(sac.policy, name), [32, 32], 3).state_dict()
        )
    ref_actor = copy.deepcopy(sac.policy.actor)
    alpha = EntropyCoefficient("auto", sac.target_entropy, sac.lr_schedule(1))
    np.random.seed(3)
    th.manual_seed(4)
    sac.train(gradient_steps=3, batch_size=32)
    np.random.seed(3)
    th.manual_seed(4)
    for _ in range(3):
        sac_update(fused, alpha, sac.replay_buffer.sample(32), sac.gamma, sac.tau)
    for p, q in zip(sac.policy.actor.parameters(), fused.actor.parameters()):
        th.testing.assert_close(p, q, rtol=1e-4, atol=1e-6)
    assert not all(th.equal(p, q) for p, q in zip(ref_actor.parameters(), fused.actor.parameters()))
    expected = EnsembleCritic.from_continuous_critic(sac.policy.critic, [32, 32], 3)
    for p, q in zip(expected.parameters(), fused.critic.parameters()):
        th.testing.assert_close(p, q, rtol=1e-4, atol=1e-6)


def test_fused_adam_equals_default_adam():
    th.manual_seed(0)
    a = th.nn.Sequential(th.nn.Linear(8, 32), th.nn.ReLU(), th.nn.Linear(32, 1))
    b = copy.deepcopy(a)
    opt_a = th.optim.Adam(a.parameters(), lr=1e-3)
    opt_b = th.optim.Adam(b.parameters(), lr=1e-3, fused=True)
    for _ in range(20):
        x = th.randn(16, 8)
        for net, opt in ((a, opt_a), (b, opt_b)):
            opt.zero_grad()
            (net(x) ** 2).mean().backward()
            opt.step()
    for p, q in zip(a.parameters(), b.parameters()):
        th.testing.assert_close(p, q, rtol=1e-5, atol=1e-6)
