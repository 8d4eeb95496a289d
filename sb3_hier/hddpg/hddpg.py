"""HierarchicalDDPG: the seed's ablation — the same SAC manager and relabeling over a deterministic DDPG worker."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise, NormalActionNoise
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, Schedule

from sb3_hier.common.hierarchy import HierarchicalOffPolicyAlgorithm
from sb3_hier.common.overlap import OverlappedTraining
from sb3_hier.common.policies import HierarchicalPolicy
from sb3_hier.common.updates import deterministic_update
from sb3_hier.common.validation import check_float
from sb3_hier.hddpg.policies import HierarchicalDDPGPolicy


class HierarchicalDDPG(OverlappedTraining, HierarchicalOffPolicyAlgorithm):
    """HierarchicalSAC with the worker replaced by DDPG (deterministic actor, one critic, Gaussian action noise).

    Only the worker differs: its update is SB3's TD3 step with one critic, no target smoothing and no policy delay
    (i.e. DDPG), and the relabeling scores goals with HIRO's Gaussian surrogate around the deterministic action.
    The arguments are :class:`~sb3_hier.hsac.HierarchicalSAC`'s without its entropy options, plus:

    :param action_noise_std: std of the Gaussian exploration noise on the worker's scaled actions (used when
        ``action_noise`` is not given, and as the σ of the relabeling surrogate).
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {  # one class: it flattens Dict observations itself
        "MlpPolicy": HierarchicalDDPGPolicy,
        "MultiInputPolicy": HierarchicalDDPGPolicy,
    }

    def __init__(
        self,
        policy: str | type[HierarchicalPolicy] = "MlpPolicy",
        env: GymEnv | str | None = None,
        learning_rate: float | Schedule = 3e-4,
        buffer_size: int = 1_000_000,
        learning_starts: int = 100,
        batch_size: int = 256,
        tau: float = 0.005,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 1,
        gradient_steps: int = 1,
        action_noise: ActionNoise | None = None,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        optimize_memory_usage: bool = False,
        action_noise_std: float = 0.1,
        goal_dims: str | list[int] | np.ndarray | dict[str, list[int]] = "auto",
        goal_range: str | float | list[float] | np.ndarray = "auto",
        manager_period: int = 10,
        manager_kwargs: dict[str, Any] | None = None,
        worker_kwargs: dict[str, Any] | None = None,
        overlap_updates_with_env: bool = False,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ) -> None:
        self.action_noise_std = action_noise_std
        super().__init__(
            policy,
            env,
            learning_rate,
            buffer_size,
            learning_starts,
            batch_size,
            tau,
            gamma,
            train_freq,
            gradient_steps,
            action_noise,
            replay_buffer_class,
            replay_buffer_kwargs,
            optimize_memory_usage,
            goal_dims,
            goal_range,
            manager_period,
            manager_kwargs,
            worker_kwargs,
            overlap_updates_with_env,
            policy_kwargs,
            stats_window_size,
            tensorboard_log,
            verbose,
            seed,
            device,
            _init_setup_model,
        )

    def _validate_configuration(self) -> None:
        super()._validate_configuration()
        check_float("action_noise_std", self.action_noise_std, minimum=0.0, strict=True)
        if self.action_noise is None:
            n_actions = int(np.prod(self.action_space.shape))  # type: ignore[arg-type]
            self.action_noise = NormalActionNoise(np.zeros(n_actions), self.action_noise_std * np.ones(n_actions))

    def _policy_constructor_kwargs(self) -> dict[str, Any]:
        return {**super()._policy_constructor_kwargs(), "exploration_std": float(self.action_noise_std)}

    def _worker_gradient_step(self, batch: Any, step: int) -> dict[str, th.Tensor]:
        return deterministic_update(self.policy.worker, batch, self.gamma, self.tau, update_actor=True)  # type: ignore[arg-type]
