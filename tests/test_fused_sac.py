"""The closed-form SAC step is the autograd reference: same weights, batch and seed in → same numbers out.

Each fused piece is pinned against the straightforward version: gradients of one step, parameters and optimizer
moments after several steps, the logged losses, and the relabel log-likelihood, including the corners where a
hand-derived gradient is most easily wrong (clamped log-σ, actions at ±1, one critic, no hidden layer).
"""

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import SAC
from torch import nn

from sb3_hier.common.fused_sac import fused_log_likelihood, fused_sac_unsupported_reason, fused_sac_update
from sb3_hier.common.updates import EntropyCoefficient, TransitionBatch, sac_update
from sb3_hier.hsac import HierarchicalSAC


def _policy(net_arch=(32, 32), n_critics=2, obs_dim=5, act_dim=3, **kwargs):
    env = gym.make("Pendulum-v1")
    env.observation_space = gym.spaces.Box(-5, 5, (obs_dim,), np.float32)
    env.action_space = gym.spaces.Box(-1, 1, (act_dim,), np.float32)
    sac = SAC("MlpPolicy", env, policy_kwargs={"net_arch": list(net_arch), "n_critics": n_critics, **kwargs}, seed=0)
    return sac.policy


def _batch(policy, n=64, seed=0):
    g = th.Generator().manual_seed(seed)
    obs_dim = policy.observation_space.shape[0]
    act_dim = policy.action_space.shape[0]
    return TransitionBatch(
        th.randn(n, obs_dim, generator=g),
        th.rand(n, act_dim, generator=g) * 2 - 1,
        th.randn(n, obs_dim, generator=g),
        (th.rand(n, 1, generator=g) < 0.2).float(),
        th.randn(n, 1, generator=g),
    )


def _pair(ent_coef, **policy_kwargs):
    reference = _policy(**policy_kwargs)
    fused = copy.deepcopy(reference)
    target = -float(reference.action_space.shape[0])
    alpha = EntropyCoefficient(ent_coef, target_entropy=target, learning_rate=3e-4)
    return (reference, alpha), (fused, copy.deepcopy(alpha))


def _step_both(ref, ref_alpha, fused, fused_alpha, n_steps: int, alternate_targets: bool = False) -> None:
    """``n_steps`` autograd steps on ``ref`` and closed-form steps on ``fused`` on the same batches and noise, then
    the two policies' parameters must agree."""
    for step in range(n_steps):
        batch = _batch(ref, seed=step)
        update_target = step % 2 == 0 if alternate_targets else True
        th.manual_seed(step)
        sac_update(ref, ref_alpha, batch, 0.99, 0.005, update_target=update_target)
        th.manual_seed(step)
        fused_sac_update(fused, fused_alpha, batch, 0.99, 0.005, update_target=update_target)
    for (name, p), q in zip(ref.state_dict().items(), fused.state_dict().values()):
        th.testing.assert_close(q, p, rtol=1e-4, atol=2e-5, msg=name)


def _grads(module: nn.Module):
    return {name: p.grad.clone() for name, p in module.named_parameters() if p.grad is not None}


@pytest.mark.parametrize(
    "policy_kwargs",
    [
        {},
        {"net_arch": [16], "n_critics": 1},
        {"net_arch": [], "n_critics": 3, "act_dim": 1},
        {"net_arch": [24, 8, 16], "obs_dim": 2},
    ],
    ids=["twin-32x32", "one-critic-16", "no-hidden-3-critics", "three-layers"],
)
@pytest.mark.parametrize("ent_coef", [0.2, "auto_0.5"])
def test_one_step_has_the_same_gradients_losses_and_parameters(ent_coef, policy_kwargs):
    (ref, ref_alpha), (fused, fused_alpha) = _pair(ent_coef, **policy_kwargs)
    batch = _batch(ref)
    th.manual_seed(3)
    ref_logs = sac_update(ref, ref_alpha, batch, 0.99, 0.005)
    th.manual_seed(3)
    fused_logs = fused_sac_update(fused, fused_alpha, batch, 0.99, 0.005)

    assert set(ref_logs) == set(fused_logs)
    for key in ref_logs:
        th.testing.assert_close(fused_logs[key], ref_logs[key], rtol=1e-5, atol=1e-6, msg=key)
    # critic grads are the critic loss's, actor grads the actor loss's (SB3 zeroes each before its backward)
    for part in ("actor", "critic"):
        ref_grads, fused_grads = _grads(getattr(ref, part)), _grads(getattr(fused, part))
        assert ref_grads.keys() == fused_grads.keys() and ref_grads
        for name in ref_grads:
            th.testing.assert_close(fused_grads[name], ref_grads[name], rtol=1e-4, atol=1e-6, msg=f"{part}.{name}")
    for (name, p), q in zip(ref.state_dict().items(), fused.state_dict().values()):
        th.testing.assert_close(q, p, rtol=1e-5, atol=1e-6, msg=name)
    if ref_alpha.learned:
        th.testing.assert_close(fused_alpha.log_ent_coef, ref_alpha.log_ent_coef)


def test_several_steps_keep_parameters_and_adam_moments_together():
    (ref, ref_alpha), (fused, fused_alpha) = _pair("auto")
    _step_both(ref, ref_alpha, fused, fused_alpha, 6, alternate_targets=True)
    for part in ("actor", "critic"):
        ref_state = getattr(ref, part).optimizer.state_dict()["state"]
        fused_state = getattr(fused, part).optimizer.state_dict()["state"]
        for index, moments in ref_state.items():
            for key in ("exp_avg", "exp_avg_sq"):
                th.testing.assert_close(fused_state[index][key], moments[key], rtol=1e-3, atol=1e-8, msg=f"{part}.{key}")
    # and training moved them (the comparison is not between two untouched copies)
    assert not th.allclose(_policy().actor.mu.weight, fused.actor.mu.weight)


@pytest.mark.parametrize("bias", [5.0, -30.0], ids=["log-std-above-max", "log-std-below-min"])
def test_clamped_log_std_gets_no_gradient_through_sigma(bias):
    (ref, ref_alpha), (fused, fused_alpha) = _pair(0.2)
    for policy in (ref, fused):
        with th.no_grad():
            policy.actor.log_std.weight.mul_(0.01)
            policy.actor.log_std.bias.fill_(bias)
    batch = _batch(ref)
    th.manual_seed(0)
    sac_update(ref, ref_alpha, batch, 0.99, 0.005)
    th.manual_seed(0)
    fused_sac_update(fused, fused_alpha, batch, 0.99, 0.005)
    th.testing.assert_close(fused.actor.log_std.weight.grad, ref.actor.log_std.weight.grad)
    th.testing.assert_close(fused.actor.log_std.bias.grad, ref.actor.log_std.bias.grad)
    assert th.all(fused.actor.log_std.bias.grad == 0)


def test_log_likelihood_equals_sb3_distribution_including_actions_at_the_bounds():
    policy = _policy(net_arch=(32, 32), obs_dim=4, act_dim=2)
    n = 3000  # more than one chunk, and not a multiple of the chunk size
    g = th.Generator().manual_seed(0)
    obs = th.randn(n, 4, generator=g)
    actions = th.rand(n, 2, generator=g) * 2 - 1
    actions[:5] = 1.0
    actions[5:10] = -1.0
    with th.no_grad():
        mean, log_std, _ = policy.actor.get_action_dist_params(obs)
        expected = policy.actor.action_dist.proba_distribution(mean, log_std).log_prob(actions)
        got = fused_log_likelihood(policy, obs, actions)
    assert got.shape == (n,)
    th.testing.assert_close(got, expected, rtol=1e-5, atol=1e-4)


@pytest.mark.parametrize(
    "policy_kwargs, words",
    [
        ({"activation_fn": nn.Tanh}, "activation_fn must be nn.ReLU"),
        ({"use_sde": True}, "gSDE"),
    ],
)
def test_unsupported_policies_are_named(policy_kwargs, words):
    use_sde = policy_kwargs.pop("use_sde", False)
    env = gym.make("Pendulum-v1")
    policy = SAC("MlpPolicy", env, use_sde=use_sde, policy_kwargs={"net_arch": [8], **policy_kwargs}).policy
    reason = fused_sac_unsupported_reason(policy)
    assert reason is not None and words in reason
    assert fused_sac_unsupported_reason(SAC("MlpPolicy", env, policy_kwargs={"net_arch": [8]}).policy) is None


def test_hsac_uses_the_closed_form_step_only_when_asked(tiny_kwargs):
    # autograd by default (the closed form measured slower in eager mode, docs/benchmarks.md §1d); opt-in where it can
    model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", **tiny_kwargs)
    assert model.fused_updates is False and model._fused_levels == set()
    auto = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", fused_updates="auto", **tiny_kwargs)
    assert auto._fused_levels == {"manager", "worker"}
    tanh = {**tiny_kwargs, "policy_kwargs": {"net_arch": [8], "activation_fn": nn.Tanh}}
    assert HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", fused_updates="auto", **tanh)._fused_levels == set()
    with pytest.raises(ValueError, match=r"fused_updates=True.*manager.*activation_fn"):
        HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", fused_updates=True, **tanh)
    with pytest.raises(ValueError, match=r"fused_updates='yes'.*True, False or 'auto'"):
        HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", fused_updates="yes", **tiny_kwargs)


def test_relabeling_scores_with_the_closed_form_log_likelihood_whatever_the_update(tiny_kwargs, monkeypatch, tmp_path):
    import sb3_hier.hsac.hsac as hsac_module

    calls = []

    def counting(*args, **kwargs):
        calls.append(len(args[1]))
        return fused_log_likelihood(*args, **kwargs)

    monkeypatch.setattr(hsac_module, "fused_log_likelihood", counting)
    obs = th.zeros(5, 6 + 2)
    actions = th.zeros(5, 2)
    for fused in (False, "auto"):
        model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", fused_updates=fused, **tiny_kwargs)
        calls.clear()
        reference = model.policy.worker_log_likelihood(obs, actions)
        th.testing.assert_close(model._worker_log_likelihood(obs, actions), reference, rtol=1e-5, atol=1e-5)
        assert calls == [5], fused
    # a worker the closed form does not cover is scored by SB3's distribution
    tanh = {**tiny_kwargs, "policy_kwargs": {"net_arch": [8], "activation_fn": nn.Tanh}}
    model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", **tanh)
    calls.clear()
    th.testing.assert_close(model._worker_log_likelihood(obs, actions), model.policy.worker_log_likelihood(obs, actions))
    assert calls == []
    # the choice is not saved but made again on load, so a loaded model scores with the closed form too
    path = tmp_path / "model.zip"
    HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", **tiny_kwargs).save(path)
    loaded = HierarchicalSAC.load(path)
    calls.clear()
    th.testing.assert_close(
        loaded._worker_log_likelihood(obs, actions), loaded.policy.worker_log_likelihood(obs, actions), rtol=1e-5, atol=1e-5
    )
    assert calls == [5]


def test_hsac_learns_the_same_with_and_without_fused_updates(tiny_kwargs):
    runs = {}
    for fused in (True, False):
        model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", fused_updates=fused, **tiny_kwargs)
        model.learn(400)
        runs[fused] = model
    assert runs[True]._n_manager_updates > 0 and runs[True]._n_updates > 300
    for (name, p), q in zip(runs[False].policy.state_dict().items(), runs[True].policy.state_dict().values()):
        th.testing.assert_close(q, p, rtol=1e-5, atol=1e-5, msg=name)
    obs = np.zeros((1, runs[True].observation_space.shape[0]), np.float32)
    actions = [runs[fused].predict(obs, deterministic=True)[0] for fused in (True, False)]
    np.testing.assert_allclose(actions[0], actions[1], atol=1e-5)


@pytest.mark.parametrize(
    "optimizer_kwargs",
    [{"fused": True}, {"foreach": True}, {"foreach": False}, {"fused": True, "weight_decay": 0.01}],
    ids=["fused", "foreach", "for-loop", "fused-weight-decay"],
)
def test_optimizers_step_through_the_public_optimizer_api(optimizer_kwargs):
    """The closed form hands its gradients to ``Optimizer.step()``: step hooks run, and every Adam implementation
    gives the autograd reference's parameters and moments."""
    (ref, ref_alpha), (fused, fused_alpha) = _pair(0.2, optimizer_kwargs=optimizer_kwargs)
    steps = []
    for part in ("actor", "critic"):
        getattr(fused, part).optimizer.register_step_post_hook(lambda opt, args, kwargs, part=part: steps.append(part))
    _step_both(ref, ref_alpha, fused, fused_alpha, 3)
    assert steps == ["critic", "actor"] * 3
    for part in ("actor", "critic"):
        ref_state = getattr(ref, part).optimizer.state_dict()["state"]
        fused_state = getattr(fused, part).optimizer.state_dict()["state"]
        for index, moments in ref_state.items():
            th.testing.assert_close(fused_state[index]["step"], moments["step"], rtol=0, atol=0)
            th.testing.assert_close(fused_state[index]["exp_avg_sq"], moments["exp_avg_sq"], rtol=1e-3, atol=1e-8)


def test_poll_is_called_often_and_changes_nothing():
    (ref, ref_alpha), (fused, fused_alpha) = _pair(0.2)
    plain = copy.deepcopy(fused)
    plain_alpha = copy.deepcopy(fused_alpha)
    calls = {"fused": 0, "reference": 0}

    def count(name):
        def hook():
            calls[name] += 1

        return hook

    batch = _batch(ref)
    th.manual_seed(1)
    fused_sac_update(fused, fused_alpha, batch, 0.99, 0.005, poll=count("fused"))
    th.manual_seed(1)
    fused_sac_update(plain, plain_alpha, batch, 0.99, 0.005)
    th.manual_seed(1)
    sac_update(ref, ref_alpha, batch, 0.99, 0.005, poll=count("reference"))
    # after every layer of every pass: actor over [s; s'], 2 target + 2 critic forwards and backwards, 2 actor-loss
    # forwards and backwards, the actor's backward — the overlap gets a poll after every layer
    assert calls["fused"] >= 30 and calls["reference"] == 2
    for p, q in zip(plain.state_dict().values(), fused.state_dict().values()):
        th.testing.assert_close(q, p, rtol=0, atol=0)


def test_log_likelihood_polls_once_per_chunk():
    policy = _policy(obs_dim=4, act_dim=2)
    calls = []
    obs, actions = th.randn(3000, 4), th.rand(3000, 2) * 2 - 1
    with_hook = fused_log_likelihood(policy, obs, actions, lambda: calls.append(1))
    assert len(calls) == 3  # 1280 + 1280 + 440 rows
    th.testing.assert_close(with_hook, fused_log_likelihood(policy, obs, actions), rtol=0, atol=0)
