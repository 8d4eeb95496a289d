"""The shared updates are SB3's: same weights and batch in → the same parameters out as SAC.train / TD3.train."""

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import DDPG, SAC, TD3
from stable_baselines3.common.logger import configure

from sb3_hier.common.updates import EntropyCoefficient, deterministic_update, polyak_update_, sac_update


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


def test_fused_polyak_equals_sb3_loop():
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


def test_entropy_coefficient_errors():
    with pytest.raises(ValueError, match="ent_coef"):
        EntropyCoefficient("automatic?", -1.0, 1e-3)
    with pytest.raises(ValueError, match="ent_coef"):
        EntropyCoefficient(0.0, -1.0, 1e-3)
    with pytest.raises(ValueError, match="initial value"):
        EntropyCoefficient("auto_-1", -1.0, 1e-3)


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
            manager_batch_size=8,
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
        policy_kwargs={"net_arch": [8], "worker_kwargs": {"optimizer_kwargs": {"eps": 1e-5}}},
    )
    assert model.policy.worker.critic.optimizer.defaults["eps"] == 1e-5
    assert not model.policy.worker.critic.optimizer.defaults["fused"]
    assert model.policy.manager.critic.optimizer.defaults["fused"] is True
