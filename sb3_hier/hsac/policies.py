"""Policies of HierarchicalSAC: SAC manager + tanh-Gaussian SAC worker."""

from __future__ import annotations

import torch as th
from stable_baselines3.sac.policies import Actor

from sb3_hier.common.critics import LayerNormSACPolicy
from sb3_hier.common.log_likelihood import squashed_gaussian_log_prob
from sb3_hier.common.policies import HierarchicalPolicy


class HierarchicalSACPolicy(HierarchicalPolicy):
    """Manager and worker are both SB3 ``SACPolicy``s (tanh-squashed Gaussians with learned, state-dependent log-std),
    with LayerNorm in their critics where ``layer_norm=True`` (:class:`~sb3_hier.common.critics.LayerNormSACPolicy`).

    The off-policy correction scores goals with the worker's *real* log-likelihood of the recorded actions, including
    the tanh change of variables (as h-baselines does for a SAC worker), not HIRO's squared-error surrogate.
    """

    worker_policy_class = LayerNormSACPolicy

    def worker_log_likelihood(self, worker_obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """log π_w(a | s ⊕ g) = log N(atanh a; μ, σ) − Σ log(1 − a²), for scaled actions a in [-1, 1].

        :param worker_obs: observations concatenated with goals, ``(N, obs_dim + goal_dim)``.
        :param actions: scaled actions, ``(N, act_dim)``.
        """
        actor: Actor = self.worker.actor
        # SB3's log_prob, computed without its distribution objects (common/log_likelihood.py: same numbers, faster)
        return squashed_gaussian_log_prob(actor, worker_obs, actions)


MlpPolicy = HierarchicalSACPolicy
MultiInputPolicy = HierarchicalSACPolicy
