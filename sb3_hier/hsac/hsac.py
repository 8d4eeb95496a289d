"""HierarchicalSAC: a SAC manager proposing relative sub-goals to a goal-conditioned SAC worker (seed paper §3)."""

from __future__ import annotations

from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from torch import nn

from sb3_hier.common.fused_sac import fused_log_likelihood, fused_sac_unsupported_reason
from sb3_hier.common.hierarchy import HierarchicalOffPolicyAlgorithm
from sb3_hier.common.policies import HierarchicalPolicy
from sb3_hier.common.validation import check_ent_coef, check_int
from sb3_hier.hsac.policies import HierarchicalSACPolicy

SelfHierarchicalSAC = TypeVar("SelfHierarchicalSAC", bound="HierarchicalSAC")


class HierarchicalSAC(HierarchicalOffPolicyAlgorithm):
    """Two-level Soft Actor-Critic with HIRO's relative goals and off-policy goal relabeling.

    Every ``manager_period`` (c) steps the manager (SAC on the env observation) emits a sub-goal g, a desired
    change of the observation dims ``goal_dims``. The worker (SAC on observation ⊕ g, fixed entropy coefficient 0.2
    by default) is paid −‖s + g − s'‖ while g follows the state (g' = s + g − s'); the manager is paid the scaled sum
    of env rewards over its c steps, and its old transitions are relabeled with the goal the current worker most
    likely pursued (its real tanh-Gaussian log-likelihood of the recorded actions).

    All arguments of :class:`~sb3_hier.common.hierarchy.HierarchicalOffPolicyAlgorithm`, plus:

    :param ent_coef: the worker's entropy coefficient: a float (default 0.2, seed Table 1), ``"auto"`` or
        ``"auto_<initial value>"`` as in SB3's SAC.
    :param target_entropy: target entropy when the worker's coefficient is learned (``"auto"`` = −action_dim).
    :param target_update_interval: worker gradient steps between target-critic updates.

    Example::

        from sb3_hier import HierarchicalSAC
        model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", verbose=1).learn(20_000)
        # Dict (GoalEnv) observations: goal_dims="auto" takes the achieved_goal entry (needs the `mazes` extra)
        model = HierarchicalSAC("MultiInputPolicy", "sb3_hier/PointMaze_UMaze-v3", goal_range=4.0).learn(20_000)
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {  # one class: it flattens Dict observations itself
        "MlpPolicy": HierarchicalSACPolicy,
        "MultiInputPolicy": HierarchicalSACPolicy,
    }

    def __init__(
        self,
        policy: str | type[HierarchicalPolicy] = "MlpPolicy",
        env: GymEnv | str | None = None,
        goal_dims: str | list[int] | np.ndarray = "auto",
        goal_range: str | float | list[float] | np.ndarray = "auto",
        manager_period: int = 10,
        learning_rate: float | Schedule = 3e-4,
        ent_coef: float | str = 0.2,
        target_entropy: float | str = "auto",
        target_update_interval: int = 1,
        **kwargs: Any,
    ) -> None:
        self.ent_coef = ent_coef
        self.target_entropy = target_entropy
        self.target_update_interval = target_update_interval
        super().__init__(policy, env, goal_dims, goal_range, manager_period, learning_rate, **kwargs)

    def _validate_configuration(self) -> None:
        super()._validate_configuration()
        check_ent_coef("ent_coef", self.ent_coef)
        self.target_update_interval = check_int("target_update_interval", self.target_update_interval)

    def _policy_constructor_kwargs(self) -> dict[str, Any]:
        return {
            **super()._policy_constructor_kwargs(),
            "worker_ent_coef": self.ent_coef,
            "worker_target_entropy": self.target_entropy,
        }

    def _sac_levels(self) -> dict[str, nn.Module]:
        return {**super()._sac_levels(), "worker": self.policy.worker}

    def _setup_model(self) -> None:
        super()._setup_model()
        # Relabeling scores (batch x candidates x c) rows per manager update; the closed-form log-likelihood gives SB3's
        # numbers faster (docs/benchmarks.md §1d) for any plain-MLP worker, whichever gradient step fused_updates picks
        self._closed_form_log_likelihood = fused_sac_unsupported_reason(self.policy.worker) is None

    def _worker_log_likelihood(self, worker_input: th.Tensor, actions: th.Tensor) -> th.Tensor:
        if self._closed_form_log_likelihood:
            poll = self._core_sharing.poll if self._core_sharing is not None else None
            return fused_log_likelihood(self.policy.worker, worker_input, actions, poll)  # type: ignore[arg-type]
        return super()._worker_log_likelihood(worker_input, actions)

    def _worker_gradient_step(self, batch: Any, step: int) -> dict[str, th.Tensor]:
        update_target = (self._n_updates + step) % self.target_update_interval == 0
        assert self.policy.worker_ent_coef is not None
        return self._sac_step("worker", self.policy.worker_ent_coef, batch, self.gamma, self.tau, update_target)

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_closed_form_log_likelihood"]  # recomputed by _setup_model on load

    def learn(
        self: SelfHierarchicalSAC,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "HierarchicalSAC",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfHierarchicalSAC:
        return super().learn(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps, progress_bar)
