"""One SAC update and one deterministic (DDPG/TD3) update, each written once and used by both levels.

:func:`sac_update` is the same math, in the same order and with the same random draws, as
``stable_baselines3.SAC.train`` for one gradient step (tests/test_updates.py pins this parameter for parameter), so
manager and worker are "SAC" in exactly SB3's sense. It serves the worker on its replay batch and the manager on a
relabeled batch. :func:`deterministic_update` is ``stable_baselines3.TD3.train``'s step; with ``n_critics=1``, no
target smoothing and ``policy_delay=1`` it is DDPG (the seed's Hierarchical-DDPG worker). Both honour what SB3's
steps honour: the per-row ``discounts`` of n-step buffers (:func:`td_discount`) and batch-norm running statistics,
copied into the target networks at each target update (:func:`copy_running_stats_`).

One change from SB3 that leaves every number unchanged and does less work: the critic's weights are frozen while the
actor loss is back-propagated (SB3 computes those weight gradients and throws them away at the next ``zero_grad``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from contextlib import contextmanager
from typing import Any, NamedTuple

import numpy as np
import torch as th
import torch.nn.functional as F
from stable_baselines3.sac.policies import SACPolicy
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

from sb3_hier.common.validation import check_ent_coef


class TransitionBatch(NamedTuple):
    """What one actor-critic update consumes: the fields of SB3's ``ReplayBufferSamples``, so those fit as they are."""

    observations: th.Tensor
    actions: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    rewards: th.Tensor
    #: per-row discount of the bootstrapped value, ``(batch, 1)``, or ``None`` for the update's ``gamma``
    discounts: th.Tensor | None = None


def td_discount(batch: Any, gamma: float | th.Tensor) -> float | th.Tensor:
    """The discount of the bootstrapped value in the TD target, as SB3's ``SAC.train``/``TD3.train`` choose it.

    SB3's n-step buffers (``NStepReplayBuffer``) store a k-step return in ``rewards`` and γ^k in ``discounts``
    (k < n where the episode ended early); other buffers leave ``discounts`` at ``None``.

    :param batch: a :class:`TransitionBatch` or SB3 ``ReplayBufferSamples``.
    :param gamma: the algorithm's one-step discount.
    :return: ``batch.discounts`` when set, else ``gamma``.
    """
    discounts = getattr(batch, "discounts", None)
    return gamma if discounts is None else discounts


def running_stats(module: nn.Module) -> list[th.Tensor]:
    """The batch-norm running statistics of ``module`` (``running_mean``/``running_var`` buffers, in module order),
    the tensors SB3 collects with ``get_parameters_by_name(module, ["running_"])``.

    :param module: any module.
    """
    return [buffer for name, buffer in module.named_buffers() if "running_" in name]


def copy_running_stats_(source: nn.Module, target: nn.Module) -> None:
    """Copy the batch-norm running statistics of ``source`` into ``target`` (its target network), as SB3 does at
    every target update (``polyak_update(batch_norm_stats, batch_norm_stats_target, 1.0)``, SB3 issue #996).

    :param source: the online network.
    :param target: its target copy (same architecture).
    """
    stats = running_stats(source)
    if not stats:
        return
    targets = running_stats(target)
    if len(targets) != len(stats):
        raise ValueError(f"{type(target).__name__} has {len(targets)} running statistics, its source {len(stats)}")
    with th.no_grad():
        for t, s in zip(targets, stats):
            t.copy_(s)


class EntropyCoefficient(nn.Module):
    """SAC's entropy temperature α, fixed or learned (Haarnoja et al. 2018b), as a module so it is saved with the policy.

    :param ent_coef: a positive float (fixed α), ``"auto"`` (learned, starting at 1) or ``"auto_0.1"`` (learned,
        starting at 0.1), exactly like SB3's ``SAC(ent_coef=...)``.
    :param target_entropy: entropy target of the learned α (SB3's default is ``-action_dim``).
    :param learning_rate: Adam learning rate of log α.
    :param max_value: upper bound of a learned α (``None``: unbounded, as SB3). Each step is projected back onto
        α ≤ ``max_value``, so Adam's momentum cannot carry α past it.
    :param name: the argument's name in error messages.
    """

    def __init__(
        self,
        ent_coef: float | str,
        target_entropy: float,
        learning_rate: float,
        max_value: float | None = None,
        name: str = "ent_coef",
    ) -> None:
        super().__init__()
        self.log_ent_coef: nn.Parameter
        self.fixed_ent_coef: th.Tensor
        self.target_entropy = float(target_entropy)
        self.optimizer: th.optim.Optimizer | None = None
        learned, init_value = check_ent_coef(name, ent_coef)
        self.max_log_value: float | None = None
        if max_value is not None:
            if not learned:
                raise ValueError(f"{name}_max={max_value!r} bounds a learned α, but {name}={ent_coef!r} is fixed")
            if not max_value >= init_value:
                raise ValueError(f"{name}_max={max_value!r} is below the initial α {init_value} of {name}={ent_coef!r}")
            self.max_log_value = math.log(max_value)
        if learned:
            # log α is optimised, not α (softlearning#37), exactly as SB3 does
            self.log_ent_coef = nn.Parameter(th.log(th.ones(1) * init_value))
            self.optimizer = th.optim.Adam([self.log_ent_coef], lr=learning_rate)
        else:
            self.register_buffer("fixed_ent_coef", th.tensor(init_value))

    @property
    def learned(self) -> bool:
        """Whether α is optimised."""
        return self.optimizer is not None

    def value(self) -> th.Tensor:
        """The current α, detached from any graph."""
        if self.optimizer is not None:
            return th.exp(self.log_ent_coef.detach())
        return self.fixed_ent_coef

    def update(self, log_prob: th.Tensor) -> th.Tensor | None:
        """One step on α's loss −log α · (log π + target entropy); returns the loss (``None`` when α is fixed).

        :param log_prob: log-probabilities of freshly sampled actions, ``(batch, 1)``.
        """
        if self.optimizer is None:
            return None
        loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
        self.optimizer.zero_grad()
        loss.backward()
        self.optimizer.step()
        if self.max_log_value is not None:
            with th.no_grad():
                self.log_ent_coef.clamp_(max=self.max_log_value)
        return loss.detach()


@contextmanager
def frozen(module: nn.Module):
    """Temporarily stop gradients into ``module``'s weights (gradients still flow through it to its inputs).

    :param module: the module to freeze.
    """
    params = [p for p in module.parameters() if p.requires_grad]
    for p in params:
        p.requires_grad_(False)
    try:
        yield
    finally:
        for p in params:
            p.requires_grad_(True)


def polyak_update_(params: Sequence[th.Tensor], target_params: Sequence[th.Tensor], tau: float) -> None:
    """θ_target ← (1 − τ) θ_target + τ θ in place, tensor by tensor: the same operations as SB3's ``polyak_update``.

    :param params: online parameters.
    :param target_params: target parameters, same order and shapes.
    :param tau: soft-update coefficient.
    :raises ValueError: when the two sequences differ in length.
    """
    if len(params) != len(target_params):
        raise ValueError(f"{len(params)} parameters but {len(target_params)} target parameters")
    with th.no_grad():
        for target, param in zip(target_params, params):
            target.mul_(1.0 - tau).add_(param, alpha=tau)


def _params(modules: Iterable[nn.Module]) -> list[th.Tensor]:
    return [p for m in modules for p in m.parameters()]


def sac_update(
    policy: SACPolicy,
    ent_coef: EntropyCoefficient,
    batch: Any,
    gamma: float | th.Tensor,
    tau: float,
    update_target: bool = True,
) -> dict[str, th.Tensor]:
    """One SAC gradient step (critic, actor, α and target) on ``batch`` — SB3's ``SAC.train`` loop body.

    :param policy: an SB3 ``SACPolicy`` (actor, critic, critic_target with their optimizers).
    :param ent_coef: its entropy coefficient.
    :param batch: a :class:`TransitionBatch` or SB3 ``ReplayBufferSamples`` (actions scaled to [-1, 1]); its
        ``discounts``, when set (n-step buffers), replace ``gamma`` (:func:`td_discount`).
    :param gamma: discount (a tensor for per-sample discounts).
    :param tau: Polyak coefficient of the target critic.
    :param update_target: whether to soft-update the target critic after this step (``target_update_interval``);
        batch-norm running statistics are copied into it then, as SB3 does.
    :return: detached losses and α of this step (``critic_loss``, ``actor_loss``, ``ent_coef``, ``ent_coef_loss``).
    """
    actor, critic, critic_target = policy.actor, policy.critic, policy.critic_target
    # Actions of the current actor for the sampled states (reparameterised: a = tanh(μ + σ ε))
    actions_pi, log_prob = actor.action_log_prob(batch.observations)
    log_prob = log_prob.reshape(-1, 1)

    alpha = ent_coef.value()
    ent_coef_loss = ent_coef.update(log_prob)

    with th.no_grad():
        next_actions, next_log_prob = actor.action_log_prob(batch.next_observations)
        next_q = th.cat(critic_target(batch.next_observations, next_actions), dim=1)
        next_q, _ = th.min(next_q, dim=1, keepdim=True)
        # soft state value V(s') = min_j Q_j(s', a') − α log π(a'|s')
        next_q = next_q - alpha * next_log_prob.reshape(-1, 1)
        target_q = batch.rewards + (1 - batch.dones) * td_discount(batch, gamma) * next_q

    current_q = critic(batch.observations, batch.actions)
    critic_loss = 0.5 * sum(F.mse_loss(q, target_q) for q in current_q)
    assert isinstance(critic_loss, th.Tensor)
    critic.optimizer.zero_grad()
    critic_loss.backward()
    critic.optimizer.step()

    # Actor loss E[α log π(a|s) − min_j Q_j(s, a)] with the just-updated critic, as SB3 does
    with frozen(critic):
        q_pi = th.cat(critic(batch.observations, actions_pi), dim=1)
    min_q_pi, _ = th.min(q_pi, dim=1, keepdim=True)
    actor_loss = (alpha * log_prob - min_q_pi).mean()
    actor.optimizer.zero_grad()
    actor_loss.backward()
    actor.optimizer.step()

    if update_target:
        polyak_update_(_params([critic]), _params([critic_target]), tau)
        copy_running_stats_(critic, critic_target)
    logs = {"critic_loss": critic_loss.detach(), "actor_loss": actor_loss.detach(), "ent_coef": alpha}
    if ent_coef_loss is not None:
        logs["ent_coef_loss"] = ent_coef_loss
    return logs


def deterministic_update(
    policy: TD3Policy,
    batch: Any,
    gamma: float | th.Tensor,
    tau: float,
    update_actor: bool = True,
    target_policy_noise: float = 0.0,
    target_noise_clip: float = 0.5,
) -> dict[str, th.Tensor]:
    """One TD3/DDPG gradient step — SB3's ``TD3.train`` loop body (DDPG when n_critics=1, noise 0, delay 1).

    :param policy: an SB3 ``TD3Policy``.
    :param batch: a :class:`TransitionBatch` or SB3 ``ReplayBufferSamples``; its ``discounts``, when set (n-step
        buffers), replace ``gamma`` (:func:`td_discount`).
    :param gamma: discount.
    :param tau: Polyak coefficient of both targets.
    :param update_actor: whether this step also updates the actor and the targets (TD3's delayed policy update);
        batch-norm running statistics are copied into the targets then, as SB3 does.
    :param target_policy_noise: std of TD3's target policy smoothing (0 = DDPG).
    :param target_noise_clip: clip of that noise.
    :return: detached ``critic_loss`` (and ``actor_loss`` when the actor was updated).
    """
    actor, actor_target = policy.actor, policy.actor_target
    critic, critic_target = policy.critic, policy.critic_target
    with th.no_grad():
        next_actions = actor_target(batch.next_observations)
        if target_policy_noise > 0:
            noise = batch.actions.clone().data.normal_(0, target_policy_noise).clamp(-target_noise_clip, target_noise_clip)
            next_actions = (next_actions + noise).clamp(-1, 1)
        next_q = th.cat(critic_target(batch.next_observations, next_actions), dim=1)
        next_q, _ = th.min(next_q, dim=1, keepdim=True)
        target_q = batch.rewards + (1 - batch.dones) * td_discount(batch, gamma) * next_q

    current_q = critic(batch.observations, batch.actions)
    critic_loss = sum(F.mse_loss(q, target_q) for q in current_q)
    assert isinstance(critic_loss, th.Tensor)
    critic.optimizer.zero_grad()
    critic_loss.backward()
    critic.optimizer.step()
    logs = {"critic_loss": critic_loss.detach()}

    if update_actor:
        with frozen(critic):
            q1 = critic.q1_forward(batch.observations, actor(batch.observations))
        actor_loss = -q1.mean()
        actor.optimizer.zero_grad()
        actor_loss.backward()
        actor.optimizer.step()
        polyak_update_(_params([critic]), _params([critic_target]), tau)
        polyak_update_(_params([actor]), _params([actor_target]), tau)
        copy_running_stats_(critic, critic_target)
        copy_running_stats_(actor, actor_target)
        logs["actor_loss"] = actor_loss.detach()
    return logs


def level_optimizers(level: Any, ent_coef: EntropyCoefficient | None) -> list[th.optim.Optimizer]:
    """The optimizers one level's learning rate applies to: actor, critic and, when α is learned, α's.

    :param level: an SB3 ``SACPolicy`` or ``TD3Policy``.
    :param ent_coef: its entropy coefficient (``None`` for a deterministic level).
    """
    optimizers = [level.actor.optimizer, level.critic.optimizer]
    if ent_coef is not None and ent_coef.optimizer is not None:
        optimizers.append(ent_coef.optimizer)
    return optimizers


def mean_logs(logs: list[dict[str, th.Tensor]]) -> dict[str, float]:
    """Average a list of per-step log dicts into floats (one device sync for all of them).

    :param logs: the dicts returned by the update functions.
    """
    keys = sorted({k for d in logs for k in d})
    out: dict[str, float] = {}
    for k in keys:
        values = [d[k].reshape(()) for d in logs if k in d]
        out[k] = float(np.mean(th.stack(values).cpu().numpy())) if values else float("nan")
    return out
