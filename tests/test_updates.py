"""The shared updates are SB3's: same weights and batch in → the same parameters out as SAC.train / TD3.train."""

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import DDPG, SAC, TD3
from stable_baselines3.common.buffers import NStepReplayBuffer
from stable_baselines3.common.logger import configure
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from sb3_hier.common.updates import (
    EntropyCoefficient,
    TransitionBatch,
    deterministic_update,
    polyak_update_,
    running_stats,
    sac_update,
)


class BatchNormExtractor(BaseFeaturesExtractor):
    """Linear → BatchNorm1d → ReLU: a features extractor with running statistics (SB3 issue #996)."""

    def __init__(self, observation_space: gym.spaces.Box, features_dim: int = 8) -> None:
        super().__init__(observation_space, features_dim)
        self.net = nn.Sequential(nn.Linear(observation_space.shape[0], features_dim), nn.BatchNorm1d(features_dim), nn.ReLU())

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return self.net(observations)


#: variants SB3's own steps handle and ours must match: n-step returns (per-row ``discounts``) and batch norm
VARIANTS = {
    "n-step": {"replay_buffer_class": NStepReplayBuffer, "replay_buffer_kwargs": {"n_steps": 3, "gamma": 0.99}},
    "batch-norm": {"policy_kwargs": {"net_arch": [32, 32], "features_extractor_class": BatchNormExtractor}},
}


def _fill(model, n=200, seed=0):
    """Random transitions in the model's replay buffer (no training)."""
    rng = np.random.default_rng(seed)
    env = model.get_env()
    obs_dim = env.observation_space.shape[0]
    act_dim = env.action_space.shape[0]
    for _ in range(n):
        model.replay_buffer.add(
            rng.normal(size=(1, obs_dim)).astype(np.float32),
            rng.normal(size=(1, obs_dim)).astype(np.float32),
            rng.uniform(-1, 1, size=(1, act_dim)).astype(np.float32),
            rng.normal(size=1).astype(np.float32),
            rng.random(1) < 0.1,
            [{}],
        )
    model.set_logger(configure(None, []))


def _assert_same_parameters(a: th.nn.Module, b: th.nn.Module):
    assert a.state_dict().keys() == b.state_dict().keys()
    for (name, p), (_, q) in zip(a.state_dict().items(), b.state_dict().items()):
        th.testing.assert_close(p, q, rtol=1e-6, atol=1e-7, msg=name)


@pytest.mark.parametrize("ent_coef", [0.2, "auto", "auto_0.1"])
def test_sac_update_equals_sb3_sac_train(ent_coef):
    sac = SAC("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs={"net_arch": [32, 32]}, ent_coef=ent_coef, seed=0)
    _fill(sac)
    policy = copy.deepcopy(sac.policy)  # copies the optimizers with it
    alpha = EntropyCoefficient(ent_coef, target_entropy=sac.target_entropy, learning_rate=sac.lr_schedule(1))

    np.random.seed(1)
    th.manual_seed(2)
    sac.train(gradient_steps=4, batch_size=32)

    np.random.seed(1)
    th.manual_seed(2)
    for _ in range(4):
        sac_update(policy, alpha, sac.replay_buffer.sample(32), sac.gamma, sac.tau)

    _assert_same_parameters(sac.policy, policy)
    if sac.ent_coef_optimizer is not None:
        th.testing.assert_close(sac.log_ent_coef.detach(), alpha.log_ent_coef.detach())
    # the update really changed something (the comparison is not vacuous)
    fresh = SAC("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs={"net_arch": [32, 32]}, ent_coef=ent_coef, seed=0)
    assert not th.allclose(fresh.policy.actor.mu.weight, policy.actor.mu.weight)


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_sac_update_equals_sb3_sac_train_with_n_step_buffers_and_batch_norm(variant):
    kwargs = {"policy_kwargs": {"net_arch": [32, 32]}, **copy.deepcopy(VARIANTS[variant])}  # SB3 edits policy_kwargs
    sac = SAC("MlpPolicy", gym.make("Pendulum-v1"), ent_coef="auto", seed=0, **kwargs)
    _fill(sac)
    policy = copy.deepcopy(sac.policy)
    alpha = EntropyCoefficient("auto", target_entropy=sac.target_entropy, learning_rate=sac.lr_schedule(1))
    if variant == "n-step":  # the batches really carry discounts other than gamma (k-step returns, k = 1..3)
        np.random.seed(0)
        discounts = sac.replay_buffer.sample(256).discounts.numpy().ravel()
        assert np.isclose(discounts, 0.99**3).any() and np.isclose(discounts, 0.99).any()

    np.random.seed(1)
    th.manual_seed(2)
    sac.train(gradient_steps=4, batch_size=32)

    np.random.seed(1)
    th.manual_seed(2)
    policy.set_training_mode(True)  # as SAC.train does: batch norm updates its running statistics
    for _ in range(4):
        sac_update(policy, alpha, sac.replay_buffer.sample(32), sac.gamma, sac.tau)

    _assert_same_parameters(sac.policy, policy)  # state_dicts: the target critic's running statistics included
    if variant == "batch-norm":
        stats, target_stats = running_stats(policy.critic), running_stats(policy.critic_target)
        assert stats and not th.allclose(stats[0], th.zeros_like(stats[0]))  # they moved, and were copied
        for a, b in zip(stats, target_stats):
            th.testing.assert_close(a, b)


def _raise_target_values(policy):
    """Add 10 to every target Q-value, so that the discount of the bootstrapped value weighs in the critic loss."""
    with th.no_grad():
        for q in policy.critic_target.q_networks:
            q[-1].bias += 10.0


def _explicit_critic_loss(policy, batch, discounts, alpha, seed):
    """½ Σ_j mean((Q_j(s, a) − y)²) with y = r + (1 − d) · discounts · (min_j Q'_j(s', a') − α log π(a'|s')), where
    a' is the second draw after ``th.manual_seed(seed)`` (the first is the actor loss's), as in SB3's step."""
    with th.no_grad():
        th.manual_seed(seed)
        policy.actor.action_log_prob(batch.observations)
        next_actions, next_log_prob = policy.actor.action_log_prob(batch.next_observations)
        next_q = th.cat(policy.critic_target(batch.next_observations, next_actions), dim=1).min(dim=1, keepdim=True)[0]
        target = batch.rewards + (1 - batch.dones) * discounts * (next_q - alpha * next_log_prob.reshape(-1, 1))
        return 0.5 * sum(th.nn.functional.mse_loss(q, target) for q in policy.critic(batch.observations, batch.actions))


def test_sac_critic_target_uses_the_batch_discounts():
    sac = SAC("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs={"net_arch": [16]}, seed=0)
    policy = sac.policy
    _raise_target_values(policy)
    g = th.Generator().manual_seed(0)
    n = 64
    batch = TransitionBatch(
        th.randn(n, 3, generator=g),
        th.rand(n, 1, generator=g) * 2 - 1,
        th.randn(n, 3, generator=g),
        (th.rand(n, 1, generator=g) < 0.2).float(),
        th.randn(n, 1, generator=g),
        discounts=th.rand(n, 1, generator=g),  # any per-row discounts, e.g. gamma**k of a k-step return
    )
    alpha = EntropyCoefficient(0.2, target_entropy=-1.0, learning_rate=3e-4)
    expected = _explicit_critic_loss(policy, batch, batch.discounts, 0.2, seed=5)
    with_gamma = _explicit_critic_loss(policy, batch, 0.99, 0.2, seed=5)
    assert not th.allclose(expected, with_gamma, rtol=0.1)  # ignoring the discounts would be seen

    th.manual_seed(5)
    logs = sac_update(policy, alpha, batch, 0.99, 0.005)
    th.testing.assert_close(logs["critic_loss"], expected, rtol=1e-5, atol=1e-6)


def test_deterministic_critic_target_uses_the_batch_discounts():
    ddpg = DDPG("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs={"net_arch": [16]}, seed=0)
    policy = ddpg.policy
    _raise_target_values(policy)
    g = th.Generator().manual_seed(0)
    n = 64
    obs, actions, next_obs = th.randn(n, 3, generator=g), th.rand(n, 1, generator=g) * 2 - 1, th.randn(n, 3, generator=g)
    dones, rewards = (th.rand(n, 1, generator=g) < 0.2).float(), th.randn(n, 1, generator=g)
    discounts = th.rand(n, 1, generator=g)
    with th.no_grad():
        next_q = th.cat(policy.critic_target(next_obs, policy.actor_target(next_obs)), dim=1).min(dim=1, keepdim=True)[0]
        expected, with_gamma = (
            sum(th.nn.functional.mse_loss(q, rewards + (1 - dones) * d * next_q) for q in policy.critic(obs, actions))
            for d in (discounts, 0.99)
        )
    assert not th.allclose(expected, with_gamma, rtol=0.1)  # ignoring the discounts would be seen
    logs = deterministic_update(policy, TransitionBatch(obs, actions, next_obs, dones, rewards, discounts), 0.99, 0.005)
    th.testing.assert_close(logs["critic_loss"], expected, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_deterministic_update_equals_sb3_td3_train_with_n_step_buffers_and_batch_norm(variant):
    kwargs = {"policy_kwargs": {"net_arch": [32, 32]}, **copy.deepcopy(VARIANTS[variant])}  # SB3 edits policy_kwargs
    td3 = TD3("MlpPolicy", gym.make("Pendulum-v1"), seed=0, **kwargs)
    _fill(td3)
    policy = copy.deepcopy(td3.policy)

    np.random.seed(1)
    th.manual_seed(2)
    td3.train(gradient_steps=4, batch_size=32)

    np.random.seed(1)
    th.manual_seed(2)
    policy.set_training_mode(True)
    for step in range(1, 5):
        deterministic_update(
            policy,
            td3.replay_buffer.sample(32),
            td3.gamma,
            td3.tau,
            update_actor=step % td3.policy_delay == 0,
            target_policy_noise=td3.target_policy_noise,
            target_noise_clip=td3.target_noise_clip,
        )
    _assert_same_parameters(td3.policy, policy)


@pytest.mark.parametrize("algo", ["ddpg", "td3"])
def test_deterministic_update_equals_sb3(algo):
    if algo == "ddpg":
        model = DDPG("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs={"net_arch": [32, 32]}, seed=0)
        noise, delay = 0.0, 1
    else:
        model = TD3("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs={"net_arch": [32, 32]}, seed=0)
        noise, delay = model.target_policy_noise, model.policy_delay
    _fill(model)
    policy = copy.deepcopy(model.policy)

    np.random.seed(1)
    th.manual_seed(2)
    model.train(gradient_steps=4, batch_size=32)

    np.random.seed(1)
    th.manual_seed(2)
    for step in range(1, 5):
        deterministic_update(
            policy,
            model.replay_buffer.sample(32),
            model.gamma,
            model.tau,
            update_actor=step % delay == 0,
            target_policy_noise=noise,
            target_noise_clip=model.target_noise_clip,
        )
    _assert_same_parameters(model.policy, policy)


def test_polyak_equals_sb3_loop():
    from stable_baselines3.common.utils import polyak_update

    th.manual_seed(0)
    src = th.nn.Sequential(th.nn.Linear(5, 7), th.nn.Linear(7, 3))
    t1, t2 = copy.deepcopy(src), copy.deepcopy(src)
    for p in t1.parameters():
        p.data.normal_()
    t2.load_state_dict(t1.state_dict())
    polyak_update(src.parameters(), t1.parameters(), 0.3)
    polyak_update_(list(src.parameters()), list(t2.parameters()), 0.3)
    _assert_same_parameters(t1, t2)
    before = copy.deepcopy(t2.state_dict())
    with pytest.raises(ValueError, match="4 parameters but 2 target"):
        polyak_update_(list(src.parameters()), list(t2.parameters())[:2], 0.3)
    for name, value in t2.state_dict().items():  # refused before touching any target
        assert th.equal(value, before[name]), name


def test_entropy_coefficient_errors():
    with pytest.raises(ValueError, match="ent_coef"):
        EntropyCoefficient("automatic?", -1.0, 1e-3)
    with pytest.raises(ValueError, match="ent_coef"):
        EntropyCoefficient(0.0, -1.0, 1e-3)
    with pytest.raises(ValueError, match="initial value"):
        EntropyCoefficient("auto_-1", -1.0, 1e-3)


def test_entropy_coefficient_bound_holds_against_a_runaway_and_is_checked():
    # log π far above the target entropy on every step: unbounded, α grows by ~lr per step in log space
    free = EntropyCoefficient("auto_0.1", target_entropy=0.0, learning_rate=0.1)
    bounded = EntropyCoefficient("auto_0.1", target_entropy=0.0, learning_rate=0.1, max_value=0.3)
    saturated = th.full((8, 1), 20.0)
    for _ in range(50):
        free.update(saturated)
        bounded.update(saturated)
    assert free.value().item() > 1.0
    assert bounded.value().item() == pytest.approx(0.3)
    for _ in range(20):  # once the entropy is above target it comes down (after Adam's momentum turns, ~6 steps)
        bounded.update(th.full((8, 1), -20.0))
    assert bounded.value().item() < 0.2
    with pytest.raises(ValueError, match="manager_ent_coef_max=0.5 bounds a learned α, but manager_ent_coef=0.2 is fixed"):
        EntropyCoefficient(0.2, 0.0, 1e-3, max_value=0.5, name="manager_ent_coef")
    with pytest.raises(ValueError, match="ent_coef_max=0.05 is below the initial α 0.1"):
        EntropyCoefficient("auto_0.1", 0.0, 1e-3, max_value=0.05)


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


def _all_optimizers(model):
    return [model.policy.manager.actor.optimizer, model.policy.manager.critic.optimizer] + [
        model.policy.worker.actor.optimizer,
        model.policy.worker.critic.optimizer,
    ]


def test_hsac_uses_the_fused_adam_kernel_by_default_and_learns_the_same_numbers():
    from sb3_hier import HierarchicalSAC

    def trained(fused: bool):
        model = HierarchicalSAC(
            "MlpPolicy",
            "sb3_hier/PointMass-v0",
            learning_starts=50,
            batch_size=16,
            manager_kwargs={"batch_size": 8},
            policy_kwargs={"net_arch": [16], "fused_optimizers": fused},
            seed=3,
        )
        model.learn(120)
        return model

    fused, plain = trained(True), trained(False)
    assert all(opt.defaults["fused"] is True for opt in _all_optimizers(fused))
    assert all(not opt.defaults["fused"] for opt in _all_optimizers(plain))
    for p, q in zip(fused.policy.parameters(), plain.policy.parameters()):
        th.testing.assert_close(p, q, rtol=1e-4, atol=1e-5)


def test_user_optimizer_kwargs_win_over_the_fused_default():
    from sb3_hier import HierarchicalSAC

    model = HierarchicalSAC(
        "MlpPolicy",
        "sb3_hier/PointMass-v0",
        policy_kwargs={"net_arch": [8], "worker_net_kwargs": {"optimizer_kwargs": {"eps": 1e-5}}},
    )
    assert model.policy.worker.critic.optimizer.defaults["eps"] == 1e-5
    assert not model.policy.worker.critic.optimizer.defaults["fused"]
    assert model.policy.manager.critic.optimizer.defaults["fused"] is True


def test_hsac_with_batch_norm_and_n_step_buffer(tiny_kwargs):
    """A batch-norm worker's target critic gets the running statistics; an n-step worker buffer hands its discounts
    to the update."""
    from sb3_hier import HierarchicalSAC

    kwargs = {
        **tiny_kwargs,
        "policy_kwargs": {
            **tiny_kwargs["policy_kwargs"],
            "worker_net_kwargs": {"features_extractor_class": BatchNormExtractor},
        },
    }
    kwargs.update(replay_buffer_class=NStepReplayBuffer, replay_buffer_kwargs={"n_steps": 3, "gamma": 0.99})
    model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", **kwargs)
    model.learn(150)
    assert model._n_updates > 50
    stats, target_stats = running_stats(model.policy.worker.critic), running_stats(model.policy.worker.critic_target)
    assert stats and not th.allclose(stats[0], th.zeros_like(stats[0]))
    for a, b in zip(stats, target_stats):
        th.testing.assert_close(a, b)
    assert model.replay_buffer.sample(8).discounts is not None
