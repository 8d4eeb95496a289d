"""SAC's gradient step with hand-derived gradients: :func:`sb3_hier.common.updates.sac_update`, minus autograd.

For a plain ReLU MLP, tanh-Gaussian actor and twin-Q critic the gradients of SAC's losses have short closed forms.
This module computes them with ``addmm``/``mm`` and a handful of element-wise ops (no autograd graph, no distribution
objects), writes them into ``p.grad`` and lets each level's own optimizer take the step (``Optimizer.step()``, so a
fused or foreach Adam, hooks and learning-rate schedules all work as with autograd). Same weights, batch and random
draws in → the same parameters out as :func:`~sb3_hier.common.updates.sac_update` (``tests/test_fused_sac.py`` pins
it to float32 rounding), so this is the same algorithm, not an approximation; :func:`sac_update` stays the reference
written in SB3's terms.

The gradients, per sample and per action dim (u = μ + σε, a = tanh u, σ = exp(clamp(ℓ, −20, 2)), α fixed or learned):

* critic: L_Q = ½ Σ_j mean((Q_j(s, a) − y)²) ⇒ ∂L/∂Q_j = (Q_j − y)/B, back-propagated through each Q network;
* actor: L_π = mean(α log π(a|s) − min_j Q_j(s, a)) with log π = Σ(−ε²/2 − ℓ − ½ log 2π) − Σ log(1 − a² + 10⁻⁶), so
  ∂L/∂a = (−∂Q_{j*}/∂a + α · 2a/(1 − a² + 10⁻⁶))/B, ∂L/∂u = ∂L/∂a · (1 − a²), ∂L/∂μ = ∂L/∂u and
  ∂L/∂ℓ = (∂L/∂u · σε − α/B) · 1[−20 ≤ ℓ ≤ 2] (the Gaussian term's dependence on μ and σ through u cancels exactly).

It does less arithmetic than autograd: one actor pass over [s; s'] (SB3 runs the same weights twice); μ and log-σ
heads as one product; −min_j Q_j back-propagated only through each row's minimising network (autograd sends zero rows
through the others); outer products by broadcasting; no ``zero_grad`` (every ``.grad`` is overwritten). Eager, with
only public torch API, that no longer makes it faster than autograd on CPU, so the algorithms use it only when asked
(``fused_updates="auto"`` or ``True``; timings: ``benchmarks/sac_step.py``, docs/benchmarks.md §1d). It is also the
form that ``torch.compile`` turns into the fastest step measured there. :func:`fused_log_likelihood` keeps its gain
and scores every relabeling candidate of a plain-MLP SAC worker.

Policies that are not of that shape (other activations, gSDE, layer or batch norm, a custom features extractor) are named by
:func:`fused_sac_unsupported_reason` and keep the autograd path.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import torch as th
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.sac.policies import LOG_STD_MAX, LOG_STD_MIN, SACPolicy
from torch import nn

from sb3_hier.common.updates import EntropyCoefficient, _params, polyak_update_, running_stats, td_discount

#: SB3's squash-correction epsilon (``SquashedDiagGaussianDistribution.epsilon``)
_SQUASH_EPS = 1e-6
_HALF_LOG_2PI = math.log(math.sqrt(2 * math.pi))

Layers = list[nn.Linear]


def _no_op() -> None:
    pass


def _relu_mlp_layers(module: nn.Module, final_relu: bool) -> Layers | None:
    """The Linear layers of ``module`` if it is exactly Linear (ReLU Linear)* [ReLU], else ``None``.

    :param module: an ``nn.Sequential`` built by SB3's ``create_mlp``.
    :param final_relu: whether the stack must end with a ReLU (SB3's actor latent) or with a Linear (a Q head).
    """
    if not isinstance(module, nn.Sequential):
        return None
    children = list(module)
    layers: Layers = []
    expect_linear = True
    for child in children:
        if expect_linear and type(child) is nn.Linear:
            layers.append(child)
        elif not expect_linear and type(child) is nn.ReLU:
            pass
        else:
            return None
        expect_linear = not expect_linear
    ends_with_relu = bool(children) and type(children[-1]) is nn.ReLU
    if final_relu and children and not ends_with_relu:
        return None
    if not final_relu and (not layers or ends_with_relu):
        return None
    return layers


def fused_sac_unsupported_reason(policy: nn.Module) -> str | None:
    """Why :func:`fused_sac_update` cannot run ``policy``, or ``None`` when it can (plain-MLP SB3 ``SACPolicy``).

    :param policy: the level's policy.
    """
    if type(policy) is not SACPolicy:
        return f"it is a {type(policy).__name__}, not stable_baselines3's SACPolicy"
    if running_stats(policy):
        return "it has batch normalization (running statistics); the closed form covers plain Linear/ReLU networks"
    actor, critic = policy.actor, policy.critic
    if actor.use_sde:
        return "it uses gSDE (use_sde=True)"
    if type(actor.mu) is not nn.Linear or type(actor.log_std) is not nn.Linear:
        return "its actor heads are not plain nn.Linear layers"
    extractors = [actor.features_extractor, critic.features_extractor, policy.critic_target.features_extractor]
    if not all(type(e) is FlattenExtractor for e in extractors) or len(policy.observation_space.shape) != 1:  # type: ignore[arg-type]
        return "it has a features extractor other than FlattenExtractor on flat observations"
    networks = [actor.latent_pi, *critic.q_networks, *policy.critic_target.q_networks]
    if _relu_mlp_layers(actor.latent_pi, final_relu=True) is None or any(
        _relu_mlp_layers(q, final_relu=False) is None for q in networks[1:]
    ):
        return "its networks are not Linear/ReLU stacks (activation_fn must be nn.ReLU; no layer norm or dropout)"
    return None


def fused_levels(levels: dict[str, nn.Module], fused_updates: bool | str) -> frozenset[str]:
    """Which SAC levels take :func:`fused_sac_update` under the algorithm's ``fused_updates`` setting.

    :param levels: the SAC-trained levels by name (``"manager"``, and ``"worker"`` for a SAC worker).
    :param fused_updates: ``False`` (the default: none, autograd everywhere), ``"auto"`` (every level
        :func:`fused_sac_unsupported_reason` accepts) or ``True`` (all of them, else ``ValueError`` naming the level
        and why).
    """
    if fused_updates is False:
        return frozenset()
    fused = set()
    for name, level in levels.items():
        reason = fused_sac_unsupported_reason(level)
        if reason is None:
            fused.add(name)
        elif fused_updates is True:
            raise ValueError(
                f"fused_updates=True, but the {name}'s policy cannot use the closed-form update: {reason}. "
                "Use fused_updates='auto' (autograd for that level) or False."
            )
    return frozenset(fused)


def _forward(layers: Layers, x: th.Tensor, relu_last: bool, poll: Callable[[], None] = _no_op) -> list[th.Tensor]:
    """Inputs of every layer followed by the output: ``[x, h_1, …, out]`` (hidden ones after their ReLU).

    :param layers: the Linear layers.
    :param x: the input batch.
    :param relu_last: whether the last layer is followed by a ReLU.
    :param poll: called after every layer (see :func:`fused_sac_update`).
    """
    acts = [x]
    for i, layer in enumerate(layers):
        h = th.addmm(layer.bias, x, layer.weight.t())
        if relu_last or i < len(layers) - 1:
            h.relu_()
        acts.append(h)
        x = h
        poll()
    return acts


def _backward(
    layers: Layers,
    acts: list[th.Tensor],
    grad_out: th.Tensor,
    relu_last: bool,
    weight_grads: bool,
    input_grad: bool,
    input_columns: slice | None = None,
    poll: Callable[[], None] = _no_op,
) -> tuple[list[tuple[th.Tensor, th.Tensor]], th.Tensor | None]:
    """Back-propagate ``grad_out`` through the MLP whose activations :func:`_forward` returned.

    :param layers: the Linear layers.
    :param acts: :func:`_forward`'s list.
    :param grad_out: ∂L/∂out.
    :param relu_last: whether the last layer had a ReLU.
    :param weight_grads: whether to return (∂L/∂W, ∂L/∂b) per layer (skipped when the weights are frozen).
    :param input_grad: whether to return ∂L/∂x.
    :param input_columns: only these columns of ∂L/∂x are needed (the action part of a Q network's input).
    :param poll: called after every layer.
    :return: the per-layer gradients (first layer first) and ∂L/∂x (or ``None``).
    """
    grads: list[tuple[th.Tensor, th.Tensor]] = []
    g = grad_out
    for i in range(len(layers) - 1, -1, -1):
        if relu_last or i < len(layers) - 1:
            # ReLU's backward from its output, as autograd computes it: pass where the output is > 0, exact 0 elsewhere
            g = g.masked_fill(acts[i + 1] <= 0, 0.0)
        if weight_grads:
            grads.append((th.mm(g.t(), acts[i]), g.sum(0)))
        if i > 0:
            # a one-unit layer (a Q head) back-propagates an outer product: broadcasting is exact and does less work
            g = g * layers[i].weight if g.shape[1] == 1 else th.mm(g, layers[i].weight)
        elif input_grad:
            weight = layers[0].weight if input_columns is None else layers[0].weight[:, input_columns]
            g = th.mm(g, weight)
        poll()
    grads.reverse()
    return grads, (g if input_grad else None)


def _set_grads(layers: Layers, grads: list[tuple[th.Tensor, th.Tensor]]) -> None:
    for layer, (gw, gb) in zip(layers, grads):
        layer.weight.grad = gw
        layer.bias.grad = gb


def _heads(policy: SACPolicy) -> tuple[nn.Linear, nn.Linear]:
    """The actor's μ and log-σ layers (:func:`fused_sac_unsupported_reason` checked that both are ``nn.Linear``)."""
    mu, log_std = policy.actor.mu, policy.actor.log_std
    assert isinstance(mu, nn.Linear) and isinstance(log_std, nn.Linear)
    return mu, log_std


class _ActorForward:
    """SB3's actor trunk and both heads on a batch: latent MLP, then [μ | ℓ] from one product with the stacked heads."""

    def __init__(self, policy: SACPolicy, obs: th.Tensor, poll: Callable[[], None] = _no_op) -> None:
        mu, log_std = _heads(policy)
        self.layers = _relu_mlp_layers(policy.actor.latent_pi, final_relu=True) or []
        self.acts = _forward(self.layers, obs, relu_last=True, poll=poll)
        self.head_weight = th.cat([mu.weight, log_std.weight])
        self.out = th.addmm(th.cat([mu.bias, log_std.bias]), self.acts[-1], self.head_weight.t())
        self.act_dim = mu.out_features

    def sample(self, rows: slice) -> _TanhGaussianSample:
        """Draw a = tanh(μ + σε) for ``rows`` of the batch (one ``normal_`` call, as ``Normal.rsample`` makes)."""
        return _TanhGaussianSample(self.out[rows, : self.act_dim], self.out[rows, self.act_dim :])

    def backward(
        self, policy: SACPolicy, rows: slice, grad_mean: th.Tensor, grad_log_std: th.Tensor, poll: Callable[[], None]
    ) -> None:
        """Write the actor's ``.grad`` for ∂L/∂μ and ∂L/∂ℓ given on ``rows`` (the other rows do not enter L)."""
        mu, log_std = _heads(policy)
        grad_out = th.cat([grad_mean, grad_log_std], dim=1)
        acts = [a[rows] for a in self.acts]
        grad_head = th.mm(grad_out.t(), acts[-1])
        grad_head_bias = grad_out.sum(0)
        mu.weight.grad, log_std.weight.grad = grad_head[: self.act_dim], grad_head[self.act_dim :]
        mu.bias.grad, log_std.bias.grad = grad_head_bias[: self.act_dim], grad_head_bias[self.act_dim :]
        if self.layers:
            grad_latent = th.mm(grad_out, self.head_weight)
            grads, _ = _backward(self.layers, acts, grad_latent, True, weight_grads=True, input_grad=False, poll=poll)
            _set_grads(self.layers, grads)


class _TanhGaussianSample:
    """One reparameterised draw a = tanh(μ + σε), σ = exp(clamp(ℓ)), with its log π and what its backward needs."""

    def __init__(self, mean: th.Tensor, raw_log_std: th.Tensor) -> None:
        self.raw_log_std = raw_log_std
        log_std = raw_log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)
        self.std = log_std.exp()
        # Same draw, in the same order, as Normal.rsample inside SB3's actor.action_log_prob
        self.eps = th.empty_like(mean).normal_()
        self.actions = th.tanh(mean + self.eps * self.std)
        self.one_minus_a2 = 1 - self.actions**2
        # log N(u; μ, σ) with u − μ = σε is −ε²/2 − ℓ − ½ log 2π; minus the tanh correction Σ log(1 − a² + eps)
        gaussian = (-0.5 * self.eps**2 - log_std - _HALF_LOG_2PI).sum(1, keepdim=True)
        self.log_prob = gaussian - th.log(self.one_minus_a2 + _SQUASH_EPS).sum(1, keepdim=True)

    def grads(self, grad_actions: th.Tensor, grad_log_prob: float) -> tuple[th.Tensor, th.Tensor]:
        """(∂L/∂μ, ∂L/∂ℓ) for L depending on the actions and, with slope ``grad_log_prob``, on log π.

        :param grad_actions: ∂L/∂a, ``(B, act_dim)``.
        :param grad_log_prob: ∂L/∂log π(a_b|s_b), the same for every sample.
        """
        # log π depends on a through the squash correction −Σ log(1 − a² + eps)
        grad_a = grad_actions + (2 * grad_log_prob) * self.actions / (self.one_minus_a2 + _SQUASH_EPS)
        grad_u = grad_a * self.one_minus_a2
        inside = (self.raw_log_std >= LOG_STD_MIN) & (self.raw_log_std <= LOG_STD_MAX)
        # ∂u/∂ℓ = σε inside the clamp; log π's own −ℓ term adds −grad_log_prob
        grad_log_std = (grad_u * self.eps * self.std - grad_log_prob) * inside
        return grad_u, grad_log_std


class _QEnsemble:
    """The Q networks of SB3's ``ContinuousCritic`` (``n_critics`` Linear/ReLU stacks on cat(s, a)).

    Each network runs on its own (the alternatives tried, one wider first-layer product or one batched ``baddbmm``,
    are in docs/benchmarks.md §1 and §1c).

    :param critic: the critic.
    """

    def __init__(self, critic: ContinuousCritic) -> None:
        self.nets = [_relu_mlp_layers(q, final_relu=False) or [] for q in critic.q_networks]

    def forward(self, x: th.Tensor, poll: Callable[[], None]) -> list[list[th.Tensor]]:
        """Every network's :func:`_forward` list ``[x, h_1, …, Q_j]``."""
        return [_forward(net, x, relu_last=False, poll=poll) for net in self.nets]

    def backward_weights(self, acts: list[list[th.Tensor]], grads_q: list[th.Tensor], poll: Callable[[], None]) -> None:
        """Write every network's ``.grad`` for ∂L/∂Q_j = ``grads_q[j]``."""
        for net, net_acts, grad_q in zip(self.nets, acts, grads_q):
            grads, _ = _backward(net, net_acts, grad_q, False, weight_grads=True, input_grad=False, poll=poll)
            _set_grads(net, grads)

    def action_grads(
        self, acts: list[list[th.Tensor]], argmin: th.Tensor, grad_min_q: float, columns: slice, poll: Callable[[], None]
    ) -> th.Tensor:
        """∂L/∂a for L = ``grad_min_q`` · Σ_b min_j Q_j(s_b, a_b): each row back-propagates through its minimising Q only.

        Autograd sends zero rows through the other networks; skipping them is exact and halves the work
        (docs/benchmarks.md §1d).
        """
        x = acts[0][0]
        out = x.new_zeros((x.shape[0], x.shape[1] - columns.start))
        for j, (net, net_acts) in enumerate(zip(self.nets, acts)):
            rows = (argmin[:, 0] == j).nonzero()[:, 0]
            if len(rows) == 0:
                continue
            picked = [x] + [a.index_select(0, rows) for a in net_acts[1:]]
            grad_q = x.new_full((len(rows), 1), grad_min_q)
            _, g = _backward(net, picked, grad_q, False, weight_grads=False, input_grad=True, input_columns=columns, poll=poll)
            assert g is not None
            out.index_copy_(0, rows, g)
        return out


def fused_sac_update(
    policy: SACPolicy,
    ent_coef: EntropyCoefficient,
    batch: Any,
    gamma: float | th.Tensor,
    tau: float,
    update_target: bool = True,
    poll: Callable[[], None] | None = None,
) -> dict[str, th.Tensor]:
    """One SAC gradient step, numerically :func:`~sb3_hier.common.updates.sac_update`, with hand-derived gradients.

    :param policy: an SB3 ``SACPolicy`` that :func:`fused_sac_unsupported_reason` accepts.
    :param ent_coef: its entropy coefficient.
    :param batch: a ``TransitionBatch`` or SB3 ``ReplayBufferSamples`` (actions scaled to [-1, 1]); its
        ``discounts``, when set (n-step buffers), replace ``gamma``, as in ``sac_update``.
    :param gamma: discount (a tensor for per-sample discounts).
    :param tau: Polyak coefficient of the target critic.
    :param update_target: whether to soft-update the target critic after this step.
    :param poll: called after every layer of every forward and backward pass (``sac_update`` calls it only twice):
        ``overlap_updates_with_env`` polls the env process there
        (:meth:`sb3_hier.common.overlap.CoreSharing.poll`). It must not touch the networks.
    :return: the same detached logs as ``sac_update``.
    """
    actor, critic = policy.actor, policy.critic
    obs = batch.observations
    n = obs.shape[0]
    poll = poll if poll is not None else _no_op
    current, following = slice(0, n), slice(n, 2 * n)
    with th.no_grad():
        # One actor pass over s and s' (the same weights serve both in SB3's step); ε is drawn for s first, as SB3 does
        actor_pass = _ActorForward(policy, th.cat([obs, batch.next_observations]), poll)
        pi = actor_pass.sample(current)
    alpha = ent_coef.value()
    ent_coef_loss = ent_coef.update(pi.log_prob)  # its own tiny autograd graph on log α

    with th.no_grad():
        next_pi = actor_pass.sample(following)
        next_actions, next_log_prob = next_pi.actions, next_pi.log_prob
        next_input = th.cat([batch.next_observations, next_actions], dim=1)
        target_qs = [acts[-1] for acts in _QEnsemble(policy.critic_target).forward(next_input, poll)]
        next_q = th.min(th.cat(target_qs, dim=1), dim=1, keepdim=True)[0] - alpha * next_log_prob
        target_q = batch.rewards + (1 - batch.dones) * td_discount(batch, gamma) * next_q

        # Critic: ∂/∂Q_j of ½ Σ_j mean((Q_j − y)²) is (Q_j − y)/B
        q_input = th.cat([obs, batch.actions], dim=1)
        q_nets = _QEnsemble(critic)
        q_acts = q_nets.forward(q_input, poll)
        diffs = [acts[-1] - target_q for acts in q_acts]
        critic_loss = sum(0.5 * diff.pow(2).mean() for diff in diffs)
        assert isinstance(critic_loss, th.Tensor)
        # no zero_grad: every critic parameter's .grad is overwritten below (SB3 zeroes, then accumulates into zeros)
        q_nets.backward_weights(q_acts, [diff / n for diff in diffs], poll)
        critic.optimizer.step()

        # Actor: with the just-updated critic, ∂(−min_j Q_j)/∂a flows through the minimising Q only (as th.min does)
        pi_input = th.cat([obs, pi.actions], dim=1)
        actions_cols = slice(obs.shape[1], None)
        q_acts = q_nets.forward(pi_input, poll)
        q_pi = th.cat([acts[-1] for acts in q_acts], dim=1)
        min_q_pi, argmin = th.min(q_pi, dim=1, keepdim=True)
        actor_loss = (alpha * pi.log_prob - min_q_pi).mean()
        grad_actions = q_nets.action_grads(q_acts, argmin, -1.0 / n, actions_cols, poll)
        actor_pass.backward(policy, current, *pi.grads(grad_actions, float(alpha) / n), poll=poll)
        actor.optimizer.step()

        if update_target:
            polyak_update_(_params([critic]), _params([policy.critic_target]), tau)
    logs = {"critic_loss": critic_loss, "actor_loss": actor_loss, "ent_coef": alpha}
    if ent_coef_loss is not None:
        logs["ent_coef_loss"] = ent_coef_loss
    return logs


#: rows per chunk of :func:`fused_log_likelihood`: a chunk's 256-wide activations (≈1.3 MB) stay in cache
_LOG_LIKELIHOOD_CHUNK = 1280


def fused_log_likelihood(
    policy: SACPolicy, observations: th.Tensor, actions: th.Tensor, poll: Callable[[], None] | None = None
) -> th.Tensor:
    """log π(a | s) of given scaled actions, numerically SB3's ``SquashedDiagGaussianDistribution.log_prob``.

    Used by the off-policy correction on (batch × candidates × c) rows at once: one product for both heads and the
    Gaussian log-density written out, without SB3's distribution objects (``Normal`` construction and validation, two
    separate head products). Timings: docs/benchmarks.md §1c.

    :param policy: a ``SACPolicy`` that :func:`fused_sac_unsupported_reason` accepts.
    :param observations: ``(N, obs_dim)``.
    :param actions: scaled actions in [-1, 1], ``(N, act_dim)``.
    :param poll: called after each chunk of rows (the overlap's env poll, as in :func:`fused_sac_update`).
    :return: ``(N,)`` log-likelihoods.
    """
    if len(observations) > _LOG_LIKELIHOOD_CHUNK:
        # Same numbers as one pass; a chunk's activations stay in cache where 12,800 rows' would spill to memory
        chunks = zip(observations.split(_LOG_LIKELIHOOD_CHUNK), actions.split(_LOG_LIKELIHOOD_CHUNK))
        out = []
        for obs_chunk, actions_chunk in chunks:
            out.append(fused_log_likelihood(policy, obs_chunk, actions_chunk))
            if poll is not None:
                poll()
        return th.cat(out)
    with th.no_grad():
        heads = _ActorForward(policy, observations).out
        act_dim = _heads(policy)[0].out_features
        mean, log_std = heads[:, :act_dim], heads[:, act_dim:].clamp(LOG_STD_MIN, LOG_STD_MAX)
        # SB3's TanhBijector.inverse: clip |a| to 1 − float eps, then atanh = ½ (log1p(a) − log1p(−a))
        eps = th.finfo(actions.dtype).eps
        clipped = actions.clamp(-1.0 + eps, 1.0 - eps)
        gaussian_actions = 0.5 * (clipped.log1p() - (-clipped).log1p())
        z = (gaussian_actions - mean) * th.exp(-log_std)
        gaussian = (-0.5 * z**2 - log_std - _HALF_LOG_2PI).sum(1)
        return gaussian - th.log(1 - actions**2 + _SQUASH_EPS).sum(1)
