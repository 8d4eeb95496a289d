"""Policies of HierarchicalDDPG: SAC manager + deterministic (DDPG) worker — the seed's ablation."""

from __future__ import annotations

import torch as th
from stable_baselines3.common.type_aliases import Schedule
from stable_baselines3.td3.policies import TD3Policy

from sb3_hier.common.policies import HierarchicalPolicy
from sb3_hier.common.updates import EntropyCoefficient


class HierarchicalDDPGPolicy(HierarchicalPolicy):
    """The manager is the same SAC policy as in HierarchicalSAC; the worker is an SB3 ``TD3Policy`` with one critic.

    A deterministic worker has no likelihood of its own. For the off-policy correction the recorded actions are
    scored as HIRO does, under a Gaussian around the worker's action with the exploration-noise std:
    log π(a | s, g) ∝ −½ ‖(a − μ(s, g)) / σ‖².

    :param exploration_std: σ of that Gaussian, in scaled action units (the algorithm sets it to its action noise).
    """

    worker_policy_class = TD3Policy

    def __init__(self, *args, exploration_std: float = 0.1, **kwargs) -> None:
        kwargs["worker_net_kwargs"] = {"n_critics": 1, **(kwargs.get("worker_net_kwargs") or {})}
        self.exploration_std = float(exploration_std)
        super().__init__(*args, **kwargs)

    def _make_worker_ent_coef(self, lr_schedule: Schedule) -> EntropyCoefficient | None:
        return None  # a deterministic worker has no entropy term

    def _get_constructor_parameters(self) -> dict:
        data = super()._get_constructor_parameters()
        data["exploration_std"] = self.exploration_std
        return data

    def worker_log_likelihood(self, worker_obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """Gaussian surrogate log-likelihood −½ Σ ((a − μ(s ⊕ g)) / σ)² (HIRO's relabeling objective).

        :param worker_obs: observations concatenated with goals, ``(N, obs_dim + goal_dim)``.
        :param actions: scaled actions, ``(N, act_dim)``.
        """
        mu = self.worker.actor(worker_obs)
        return -0.5 * (((actions - mu) / self.exploration_std) ** 2).sum(dim=-1)


MlpPolicy = HierarchicalDDPGPolicy
MultiInputPolicy = HierarchicalDDPGPolicy
