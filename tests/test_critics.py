"""LayerNorm critics (``layer_norm=True``): where the norms sit, what they bound, and that they train, save and load."""

import numpy as np
import pytest
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.sac.policies import SACPolicy
from torch import nn

from sb3_hier import HierarchicalDDPG, HierarchicalSAC, LayerNormSACPolicy
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.train import train

ENV_ID = "sb3_hier/PointMass-v0"


def tiny(**kwargs) -> dict:
    """Fresh policy kwargs per model: SB3's SAC writes ``use_sde`` into the dict it is given."""
    return dict(net_arch=[16, 16], **kwargs)


def _layer_norms(module: nn.Module) -> list[nn.LayerNorm]:
    return [m for m in module.modules() if isinstance(m, nn.LayerNorm)]


def _q_nets(policy: SACPolicy) -> list[nn.Module]:
    return [*policy.critic.q_networks, *policy.critic_target.q_networks]


def test_layer_norm_sits_after_every_hidden_linear_of_each_critic_and_is_trained():
    model = SAC(LayerNormSACPolicy, ENV_ID, policy_kwargs=dict(layer_norm=True, net_arch=[16, 8]))
    for q_net in _q_nets(model.policy):
        layers = list(q_net)
        kinds = [type(m).__name__ for m in layers]
        assert kinds == ["Linear", "LayerNorm", "ReLU", "Linear", "LayerNorm", "ReLU", "Linear"]
        assert [m.normalized_shape for m in _layer_norms(q_net)] == [(16,), (8,)]
    assert not _layer_norms(model.policy.actor)  # the critic only, as sbx's SAC
    optimised = {id(p) for group in model.policy.critic.optimizer.param_groups for p in group["params"]}
    assert all(id(p) in optimised for norm in _layer_norms(model.policy.critic) for p in norm.parameters())
    target = model.policy.critic_target.state_dict()
    assert all(th.equal(v, target[k]) for k, v in model.policy.critic.state_dict().items())


def test_without_layer_norm_the_policy_is_sb3s():
    plain = SAC("MlpPolicy", ENV_ID, policy_kwargs=tiny(), seed=0).policy
    ours = SAC(LayerNormSACPolicy, ENV_ID, policy_kwargs=tiny(), seed=0).policy
    assert list(plain.state_dict()) == list(ours.state_dict())
    assert not _layer_norms(ours)


def test_the_layer_norm_critic_stays_bounded_where_a_plain_one_grows_with_its_input():
    """|Q| <= ||w_out|| * sqrt(width) + |b_out| for any input: the normalised, ReLU'd features have norm <= sqrt(width)."""
    normed = SAC(LayerNormSACPolicy, ENV_ID, policy_kwargs=tiny(layer_norm=True), seed=0).policy
    plain = SAC("MlpPolicy", ENV_ID, policy_kwargs=tiny(), seed=0).policy
    obs, actions = 1e6 * th.randn(64, 6), th.rand(64, 2) * 2 - 1
    with th.no_grad():
        for q_net, q in zip(normed.critic.q_networks, normed.critic(obs, actions)):
            out = q_net[-1]
            bound = out.weight.norm() * np.sqrt(out.in_features) + out.bias.abs()
            assert q.abs().max() <= bound + 1e-5
        assert max(q.abs().max() for q in plain.critic(obs, actions)) > 1e3


def test_flat_sac_with_layer_norm_learns_saves_and_loads(tmp_path):
    model = SAC(LayerNormSACPolicy, ENV_ID, policy_kwargs=tiny(layer_norm=True), learning_starts=50, batch_size=16)
    model.learn(150)
    model.save(tmp_path / "sac.zip")
    loaded = SAC.load(tmp_path / "sac.zip")
    assert loaded.policy.layer_norm and _layer_norms(loaded.policy.critic)
    for (name, p), (_, q) in zip(model.policy.state_dict().items(), loaded.policy.state_dict().items()):
        assert th.equal(p, q), name
    model.policy.save(tmp_path / "policy.pth")  # the policy alone: rebuilt from its constructor parameters
    policy = LayerNormSACPolicy.load(tmp_path / "policy.pth")
    assert policy.layer_norm and list(policy.state_dict()) == list(model.policy.state_dict())


def test_hsac_layer_norm_reaches_both_levels_critics_and_survives_save_load(tmp_path):
    kwargs = dict(learning_starts=50, batch_size=16, manager_period=5, manager_kwargs=dict(batch_size=8))
    model = HierarchicalSAC("MlpPolicy", ENV_ID, policy_kwargs=tiny(layer_norm=True), **kwargs)
    for level in (model.policy.manager, model.policy.worker):
        assert level.layer_norm and len(_layer_norms(level.critic)) == 4  # 2 critics x 2 hidden layers
        assert not _layer_norms(level.actor)
    model.learn(200)
    assert model._n_manager_updates > 0 and model._n_updates > 0
    model.save(tmp_path / "hsac.zip")
    loaded = HierarchicalSAC.load(tmp_path / "hsac.zip", env=make_vec_env(ENV_ID, n_envs=1))
    assert loaded.policy.layer_norm and len(_layer_norms(loaded.policy.worker.critic)) == 4
    for (name, p), (_, q) in zip(model.policy.state_dict().items(), loaded.policy.state_dict().items()):
        assert th.equal(p, q), name
    manager_only = HierarchicalSAC("MlpPolicy", ENV_ID, policy_kwargs=tiny(manager_net_kwargs=dict(layer_norm=True)), **kwargs)
    assert _layer_norms(manager_only.policy.manager.critic) and not _layer_norms(manager_only.policy.worker.critic)
    with pytest.raises(ValueError, match="layer_norm"):  # a normed worker does not fit a plain one
        manager_only.load_worker(tmp_path / "hsac.zip")


def test_a_worker_without_a_layer_norm_critic_refuses_it_and_says_how_to_norm_the_manager():
    with pytest.raises(ValueError, match=r"layer_norm.*TD3Policy.*manager_net_kwargs=dict\(layer_norm=True\)"):
        HierarchicalDDPG("MlpPolicy", ENV_ID, policy_kwargs=tiny(layer_norm=True))
    model = HierarchicalDDPG("MlpPolicy", ENV_ID, policy_kwargs=tiny(manager_net_kwargs=dict(layer_norm=True)))
    assert _layer_norms(model.policy.manager.critic) and not _layer_norms(model.policy.worker)
    with pytest.raises(TypeError, match="layer_norm=1"):
        manager = model.policy.manager
        LayerNormSACPolicy(manager.observation_space, manager.action_space, lambda _: 1e-3, layer_norm=1)


def test_the_cli_picks_the_layer_norm_policy_for_flat_sac_only_when_asked(tmp_path):
    asked = {"policy_kwargs": {"layer_norm": True}}
    assert cfg.policy_for("sac", "MlpPolicy", asked) is LayerNormSACPolicy
    assert cfg.policy_for("sac", "MlpPolicy", {"policy_kwargs": {"net_arch": [8]}}) == "MlpPolicy"
    assert cfg.policy_for("hsac", "MlpPolicy", asked) == "MlpPolicy"  # the hierarchy's own policy takes it
    multi = {"policy_kwargs": {"layer_norm": True}}
    assert cfg.policy_for("sac", "MultiInputPolicy", multi) is LayerNormSACPolicy
    assert multi["policy_kwargs"]["features_extractor_class"].__name__ == "CombinedExtractor"
    with pytest.raises(cfg.ConfigError, match="--algo ddpg has no LayerNorm critic"):
        cfg.policy_for("ddpg", "MlpPolicy", asked)
    result = train(
        "sac",
        "sb3_hier/PointMassDense-v0",
        tmp_path / "run",
        timesteps=120,
        hparams=["policy_kwargs=dict(net_arch=[16, 16], layer_norm=True)", "learning_starts=50", "batch_size=16"],
        env_kwargs={"horizon": 40},
        eval_freq=0,
    )
    assert isinstance(result.model.policy, LayerNormSACPolicy) and _layer_norms(result.model.policy.critic)
