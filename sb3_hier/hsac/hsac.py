"""HierarchicalSAC: a SAC manager proposing relative sub-goals to a goal-conditioned SAC worker (seed paper, HIRO)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, Schedule

from sb3_hier.common.hierarchy import HierarchicalOffPolicyAlgorithm
from sb3_hier.common.overlap import OverlappedTraining
from sb3_hier.common.policies import HierarchicalPolicy
from sb3_hier.common.updates import sac_update
from sb3_hier.common.validation import check_ent_coef, check_int
from sb3_hier.hsac.policies import HierarchicalSACPolicy


class HierarchicalSAC(OverlappedTraining, HierarchicalOffPolicyAlgorithm):
    """Two-level Soft Actor-Critic with HIRO's relative goals and off-policy goal relabeling.

    Every ``manager_period`` (c) steps the manager (SAC on the env observation) emits a sub-goal g, a desired
    change of the observation dims ``goal_dims``. The worker (SAC on observation ⊕ g, fixed entropy coefficient 0.2
    by default) is paid −‖s + g − s'‖ while g follows the state (g' = s + g − s'); the manager is paid the scaled sum
    of env rewards over its c steps, and its old transitions are relabeled with the goal the current worker most
    likely pursued (its real tanh-Gaussian log-likelihood of the recorded actions).

    Arguments shared with SB3's ``SAC`` are the worker's and mean what they mean there. The manager's options are in
    ``manager_kwargs`` and the worker's reward options in ``worker_kwargs`` (:mod:`sb3_hier.common.config` lists
    every key and its default).

    :param policy: ``"MlpPolicy"`` (Box observations), ``"MultiInputPolicy"`` (Dict observations; the same class)
        or a :class:`~sb3_hier.common.policies.HierarchicalPolicy` subclass.
    :param env: the environment or its registered id: ``Box`` actions, and observations that are a 1-D ``Box`` or a
        ``Dict`` of 1-D ``Box`` entries (e.g. a gymnasium-robotics ``GoalEnv``).
    :param learning_rate: the worker's learning rate.
    :param buffer_size: the worker's replay buffer size.
    :param learning_starts: env steps of uniform random goals and actions before training starts.
    :param batch_size: the worker's minibatch size.
    :param tau: the worker's Polyak coefficient.
    :param gamma: the worker's discount.
    :param train_freq: how often the worker trains, as in SB3.
    :param gradient_steps: worker gradient steps per training round (-1: as many as env steps collected).
    :param action_noise: extra exploration noise on the worker's scaled actions.
    :param replay_buffer_class: the worker's replay buffer class (SB3 ``ReplayBuffer`` by default).
    :param replay_buffer_kwargs: its extra kwargs.
    :param optimize_memory_usage: SB3's memory-efficient worker buffer.
    :param ent_coef: the worker's entropy coefficient: a float (default 0.2, seed Table 1), ``"auto"`` or
        ``"auto_<initial value>"`` as in SB3's SAC.
    :param target_update_interval: worker gradient steps between target-critic updates.
    :param target_entropy: target entropy when the worker's coefficient is learned (``"auto"`` = −action_dim).
    :param goal_dims: observation indices a sub-goal is a relative change of; ``"auto"`` reads the env's
        ``goal_spec`` (every sb3_hier env has one), else, on a Dict space, takes its ``achieved_goal`` entry. On a Dict
        space indices address the entries concatenated in key order (``FlatObservation(space).describe()``), a key
        name stands for that entry's indices, and a mapping names indices within entries (FetchPush's gripper
        position: ``{"observation": [0, 1, 2]}``).
    :param goal_range: half-widths of the goal box (a float for all dims, or one per dim). ``"auto"`` reads the env's
        ``goal_spec`` when it covers ``goal_dims``, else measures it in the warm-up: each warm-up segment holds one
        random action for its c steps, and the range is twice the 99th percentile of how far each goal dim moved
        (:func:`~sb3_hier.common.goals.infer_goal_range`); the warm-up then lasts at least
        ``GOAL_RANGE_WARMUP_SEGMENTS`` × c steps.
    :param manager_period: the paper's c: env steps between two manager decisions (it also acts at episode start).
    :param manager_kwargs: the manager's options (:class:`~sb3_hier.common.config.ManagerConfig`), e.g.
        ``dict(learning_rate=1e-3, gradient_steps=-1)``. On a GoalEnv HER on the env goal is on by default
        (``her_kwargs``, SB3 ``HerReplayBuffer``'s options; :mod:`sb3_hier.common.her`).
    :param worker_kwargs: the worker's reward and goal options (:class:`~sb3_hier.common.config.WorkerConfig`), e.g.
        ``dict(env_reward_weight=1.0)``; on a GoalEnv its sub-goal hindsight is on by default (``hindsight_fraction``).
    :param overlap_updates_with_env: run each round of gradient steps while a ``SubprocVecEnv`` computes the next
        step (:mod:`sb3_hier.common.overlap`; speed only, each action one update stale).
    :param policy_kwargs: ``net_arch`` and ``activation_fn`` of both levels, ``manager_net_kwargs`` and
        ``worker_net_kwargs`` for per-level overrides.
    :param stats_window_size: episodes averaged in the rollout logs.
    :param tensorboard_log: TensorBoard log folder.
    :param verbose: 0 silent, 1 info, 2 debug.
    :param seed: seed of all random generators (torch, numpy, the envs, action and goal sampling).
    :param device: torch device.
    :param _init_setup_model: build the networks now (``False`` only inside ``load``).

    Example::

        from sb3_hier import HierarchicalSAC
        model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointUMaze-v0", policy_kwargs=dict(net_arch=[64, 64]))
        model.learn(20_000)
        # HIRO's manager schedule and learning rate
        hiro = dict(gradient_steps=-1, learning_rate=1e-4)
        model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", manager_kwargs=hiro)
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {  # one class: it flattens Dict observations itself
        "MlpPolicy": HierarchicalSACPolicy,
        "MultiInputPolicy": HierarchicalSACPolicy,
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
        ent_coef: float | str = 0.2,
        target_update_interval: int = 1,
        target_entropy: float | str = "auto",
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
        self.ent_coef = ent_coef
        self.target_update_interval = target_update_interval
        self.target_entropy = target_entropy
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
        check_ent_coef("ent_coef", self.ent_coef)
        self.target_update_interval = check_int("target_update_interval", self.target_update_interval)

    def _policy_constructor_kwargs(self) -> dict[str, Any]:
        return {
            **super()._policy_constructor_kwargs(),
            "worker_ent_coef": self.ent_coef,
            "worker_target_entropy": self.target_entropy,
        }

    def _worker_gradient_step(self, batch: Any, step: int) -> dict[str, th.Tensor]:
        update_target = (self._n_updates + step) % self.target_update_interval == 0
        assert self.policy.worker_ent_coef is not None
        return sac_update(self.policy.worker, self.policy.worker_ent_coef, batch, self.gamma, self.tau, update_target)
