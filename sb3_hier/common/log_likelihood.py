"""log π(a | s) of a tanh-Gaussian SB3 actor for given actions: SB3's numbers without its distribution objects.

The off-policy correction scores batch × candidates × c rows (12 800 for HIRO's settings) per manager update.
SB3's ``SquashedDiagGaussianDistribution.log_prob`` builds and validates a ``torch.distributions.Normal`` for them;
for a plain ReLU MLP actor this module writes the pass out instead — one ``addmm`` per layer, μ and log σ from one
product with the stacked heads, the Gaussian log-density by hand, in chunks whose activations stay in cache — which
gives the same numbers (to float32 rounding) in 0.49–0.78× the time (``benchmarks/sac_step.py``).
``tests/test_log_likelihood.py`` pins it to SB3's ``log_prob``; other actors (gSDE, other activations, a features
extractor other than :class:`~sb3_hier.common.extractors.ObservationSubset`) take SB3's distribution.
"""

from __future__ import annotations

import math

import torch as th
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.sac.policies import LOG_STD_MAX, LOG_STD_MIN, Actor
from torch import nn

from sb3_hier.common.extractors import ObservationSubset

#: SB3's squash-correction epsilon (``SquashedDiagGaussianDistribution.epsilon``)
_SQUASH_EPS = 1e-6
_HALF_LOG_2PI = math.log(math.sqrt(2 * math.pi))
#: rows per chunk: a chunk's 256-wide activations (≈1.3 MB) stay in cache
_CHUNK = 1280


def plain_relu_layers(actor: Actor) -> list[nn.Linear] | None:
    """The Linear layers of ``actor``'s trunk if it is a plain ReLU MLP with Linear heads on flat inputs, else ``None``.

    :param actor: an SB3 SAC ``Actor``.
    """
    extractor = type(actor.features_extractor)
    if actor.use_sde or extractor not in (FlattenExtractor, ObservationSubset) or len(actor.observation_space.shape) != 1:  # type: ignore[arg-type]
        return None
    if (
        type(actor.mu) is not nn.Linear
        or type(actor.log_std) is not nn.Linear
        or not isinstance(actor.latent_pi, nn.Sequential)
    ):
        return None
    children = list(actor.latent_pi)
    layers = children[0::2]
    if not children or len(children) % 2 or any(type(m) is not nn.Linear for m in layers):
        return None
    if any(type(m) is not nn.ReLU for m in children[1::2]):
        return None
    return layers  # type: ignore[return-value]


def squashed_gaussian_log_prob(actor: Actor, observations: th.Tensor, actions: th.Tensor) -> th.Tensor:
    """log π(a | s) = log N(atanh a; μ(s), σ(s)) − Σ log(1 − a² + 10⁻⁶), for scaled actions a in [-1, 1].

    :param actor: an SB3 SAC ``Actor``.
    :param observations: ``(N, obs_dim)``.
    :param actions: ``(N, act_dim)``.
    :return: ``(N,)`` log-likelihoods, without gradients.
    """
    with th.no_grad():
        if isinstance(actor.features_extractor, ObservationSubset):  # the subset, then the same plain MLP
            observations = actor.features_extractor(observations)
        layers = plain_relu_layers(actor)
        if layers is None:
            mean, log_std, kwargs = actor.get_action_dist_params(observations)
            return actor.action_dist.proba_distribution(mean, log_std, **kwargs).log_prob(actions)
        if len(observations) <= _CHUNK:
            return _log_prob(actor, layers, observations, actions)
        chunks = zip(observations.split(_CHUNK), actions.split(_CHUNK))
        return th.cat([_log_prob(actor, layers, obs, act) for obs, act in chunks])


def _log_prob(actor: Actor, layers: list[nn.Linear], observations: th.Tensor, actions: th.Tensor) -> th.Tensor:
    x = observations
    for layer in layers:
        x = th.addmm(layer.bias, x, layer.weight.t()).relu_()
    mu, log_std_head = actor.mu, actor.log_std
    assert isinstance(mu, nn.Linear) and isinstance(log_std_head, nn.Linear)
    heads = th.addmm(th.cat([mu.bias, log_std_head.bias]), x, th.cat([mu.weight, log_std_head.weight]).t())
    act_dim = mu.out_features
    mean, log_std = heads[:, :act_dim], heads[:, act_dim:].clamp(LOG_STD_MIN, LOG_STD_MAX)
    # SB3's TanhBijector.inverse: clip |a| to 1 − float eps, then atanh = ½ (log1p(a) − log1p(−a))
    eps = th.finfo(actions.dtype).eps
    clipped = actions.clamp(-1.0 + eps, 1.0 - eps)
    gaussian_actions = 0.5 * (clipped.log1p() - (-clipped).log1p())
    z = (gaussian_actions - mean) * th.exp(-log_std)
    gaussian = (-0.5 * z**2 - log_std - _HALF_LOG_2PI).sum(1)
    return gaussian - th.log(1 - actions**2 + _SQUASH_EPS).sum(1)
