"""log π(a | s) of a tanh-Gaussian SB3 actor for given actions: SB3's numbers without its distribution objects.

The off-policy correction scores batch × candidates × c rows (12 800 for HIRO's settings) per manager update.
SB3's ``SquashedDiagGaussianDistribution.log_prob`` builds and validates a ``torch.distributions.Normal`` for them;
writing the Gaussian log-density out, in chunks whose activations stay in cache, gives the same numbers in
0.71–0.87× the time (``benchmarks/sac_step.py``). ``tests/test_log_likelihood.py`` pins it to SB3's ``log_prob``.
"""

from __future__ import annotations

import math

import torch as th
from stable_baselines3.sac.policies import LOG_STD_MAX, LOG_STD_MIN, Actor

#: SB3's squash-correction epsilon (``SquashedDiagGaussianDistribution.epsilon``)
_SQUASH_EPS = 1e-6
_HALF_LOG_2PI = math.log(math.sqrt(2 * math.pi))
#: rows per chunk: a chunk's 256-wide activations (≈1.3 MB) stay in cache
_CHUNK = 1280


def squashed_gaussian_log_prob(actor: Actor, observations: th.Tensor, actions: th.Tensor) -> th.Tensor:
    """log π(a | s) = log N(atanh a; μ(s), σ(s)) − Σ log(1 − a² + 10⁻⁶), for scaled actions a in [-1, 1].

    :param actor: an SB3 SAC ``Actor`` (gSDE actors fall back to SB3's distribution).
    :param observations: ``(N, obs_dim)``.
    :param actions: ``(N, act_dim)``.
    :return: ``(N,)`` log-likelihoods, without gradients.
    """
    with th.no_grad():
        if actor.use_sde:
            mean, log_std, kwargs = actor.get_action_dist_params(observations)
            return actor.action_dist.proba_distribution(mean, log_std, **kwargs).log_prob(actions)
        out = [_log_prob(actor, obs, act) for obs, act in zip(observations.split(_CHUNK), actions.split(_CHUNK))]
        return th.cat(out) if len(out) != 1 else out[0]


def _log_prob(actor: Actor, observations: th.Tensor, actions: th.Tensor) -> th.Tensor:
    latent = actor.latent_pi(actor.extract_features(observations, actor.features_extractor))
    mean = actor.mu(latent)
    log_std = actor.log_std(latent).clamp(LOG_STD_MIN, LOG_STD_MAX)  # type: ignore[operator]  # a Linear without gSDE
    # SB3's TanhBijector.inverse: clip |a| to 1 − float eps, then atanh = ½ (log1p(a) − log1p(−a))
    eps = th.finfo(actions.dtype).eps
    clipped = actions.clamp(-1.0 + eps, 1.0 - eps)
    gaussian_actions = 0.5 * (clipped.log1p() - (-clipped).log1p())
    z = (gaussian_actions - mean) * th.exp(-log_std)
    gaussian = (-0.5 * z**2 - log_std - _HALF_LOG_2PI).sum(1)
    return gaussian - th.log(1 - actions**2 + _SQUASH_EPS).sum(1)
