"""What both hierarchical algorithms share: setup, the training schedule of both levels, save/load.

The data path (seed paper, HIRO)::

    env obs s ──► manager (every c steps, per env) ──► sub-goal g ──► worker(s ⊕ g) ──► env action a
    worker transition (s ⊕ g, a, r_int, s' ⊕ h(s, g, s'))        → worker buffer (SB3 ReplayBuffer)
    manager segment (s_t, g_t, ΣR, s_{t+k}, done, s_t.., a_t..)  → manager buffer (ManagerSegmentBuffer)
    train: worker ← its update (SAC or DDPG);  manager ← relabel(g_t) → SAC update

SB3's own ``collect_rollouts``/``learn`` loop drives everything; the per-step hooks are in
:mod:`~sb3_hier.common.rollout`, the equations in :mod:`~sb3_hier.common.goals` and :mod:`~sb3_hier.common.relabel`,
the options in :mod:`~sb3_hier.common.config`, the gradient steps in :mod:`~sb3_hier.common.updates`.
"""

from __future__ import annotations

import io
import pathlib
from collections.abc import Mapping
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import maybe_make_env
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, ReplayBufferSamples, Schedule
from stable_baselines3.common.utils import FloatSchedule, update_learning_rate

from sb3_hier.common.buffers import ManagerSamples, ManagerSegmentBuffer, load_buffer_pair, save_buffer_pair
from sb3_hier.common.config import ManagerConfig, WorkerConfig
from sb3_hier.common.goals import GoalBox, find_goal_spec, resolve_goal_config
from sb3_hier.common.her import GoalEnvLayout, HerOptions, detect_goal_env, relabel_env_goals, resolve_her_options
from sb3_hier.common.hindsight import append_hindsight_rows, hindsight_row_count
from sb3_hier.common.policies import SET_BY_ALGORITHM, HierarchicalPolicy, HierarchyState, worker_observation_space
from sb3_hier.common.relabel import hindsight_action_goals, relabel_samples
from sb3_hier.common.rollout import HierarchicalRollouts
from sb3_hier.common.spaces import FlatObservation
from sb3_hier.common.updates import TransitionBatch, level_optimizers, mean_logs, sac_update
from sb3_hier.common.validation import (
    check_bool,
    check_float,
    check_int,
    check_policy_alias,
    check_policy_kwargs,
    check_spaces,
    check_worker_buffer_class,
)
from sb3_hier.common.worker_transfer import copy_worker

SelfHierarchical = TypeVar("SelfHierarchical", bound="HierarchicalOffPolicyAlgorithm")


class HierarchicalOffPolicyAlgorithm(HierarchicalRollouts, OffPolicyAlgorithm):
    """Two-level off-policy agent: a SAC manager setting relative sub-goals every ``manager_period`` steps for a worker.

    The arguments are documented on :class:`~sb3_hier.hsac.HierarchicalSAC`; subclasses supply the worker's
    gradient step (:meth:`_worker_gradient_step`) and their policy class.
    """

    #: complete warm-up segments a ``goal_range="auto"`` inference waits for (the warm-up is extended to cover them)
    GOAL_RANGE_WARMUP_SEGMENTS: ClassVar[int] = 50

    policy: HierarchicalPolicy
    replay_buffer: ReplayBuffer
    manager_buffer: ManagerSegmentBuffer
    goal_box: GoalBox
    #: whether the env is a GoalEnv (:func:`~sb3_hier.common.her.detect_goal_env`), found at construction and saved
    #: with the model (a model saved before it existed loads as False: it keeps the behaviour it was trained with)
    is_goal_env: bool
    #: the manager's hindsight on the env goal, from ``manager_kwargs["her_kwargs"]`` (None: off)
    her_options: HerOptions | None
    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {}  # type: ignore[misc]

    def __init__(
        self,
        policy: str | type[HierarchicalPolicy],
        env: GymEnv | str | None,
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
        if env is not None:
            # Check the spaces before SB3 does: its messages (e.g. "use MultiInputPolicy") do not apply here
            env = maybe_make_env(env, verbose)
            check_spaces(env.observation_space, env.action_space, type(self).__name__)
            check_policy_alias(policy, env.observation_space, type(self).__name__)
        super().__init__(
            policy,
            env,  # type: ignore[arg-type]
            learning_rate,
            buffer_size=buffer_size,
            learning_starts=learning_starts,
            batch_size=batch_size,
            tau=tau,
            gamma=gamma,
            train_freq=train_freq,
            gradient_steps=gradient_steps,
            action_noise=action_noise,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            optimize_memory_usage=optimize_memory_usage,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            support_multi_env=True,
            sde_support=False,
        )
        self.requested_goal = {"goal_dims": goal_dims, "goal_range": goal_range}
        self.manager_period = manager_period
        self.manager_kwargs = manager_kwargs
        self.worker_kwargs = worker_kwargs
        self.overlap_updates_with_env = overlap_updates_with_env
        if _init_setup_model:
            self._validate_configuration()
            self._setup_model()

    @property
    def goal_dims(self) -> np.ndarray:
        """The flat observation indices the sub-goals address (``goal_box.dims``)."""
        return self.goal_box.dims

    @property
    def goal_range(self) -> np.ndarray:
        """The goal box's half-widths (``goal_box.half_range``; measured after the warm-up with ``"auto"``)."""
        return self.goal_box.half_range

    # ------------------------------------------------------------------ configuration and setup
    def _validate_configuration(self) -> None:
        """Check every hierarchical argument once, at construction, with errors that name the argument."""
        check_spaces(self.observation_space, self.action_space, type(self).__name__)
        self.manager_period = check_int("manager_period", self.manager_period, meaning="the paper's c")
        self.batch_size = check_int("batch_size", self.batch_size)
        for name in ("gamma", "tau"):
            check_float(name, getattr(self, name), minimum=0.0, maximum=1.0)
        check_bool("overlap_updates_with_env", self.overlap_updates_with_env)
        check_worker_buffer_class(self.replay_buffer_class)
        manager = ManagerConfig.from_kwargs(self.manager_kwargs)
        worker = WorkerConfig.from_kwargs(self.worker_kwargs)
        check_policy_kwargs(self.policy_kwargs, SET_BY_ALGORITHM)
        self.is_goal_env = detect_goal_env(self.observation_space, self.env)
        her = resolve_her_options(manager.her_kwargs, self.is_goal_env)  # options for an env that is no GoalEnv: refused
        if her is not None and self.overlap_updates_with_env:
            # an overlapped round runs while the env processes compute the next step: a compute_reward call through
            # the same pipe would read that step's answer
            raise ValueError(
                "overlap_updates_with_env=True with hindsight on the env goal (manager_kwargs['her_kwargs'], on by default "
                "for GoalEnvs): HER calls the env's compute_reward during training, while the env computes the next "
                "step. Set overlap_updates_with_env=False, or manager_kwargs['her_kwargs']=None"
            )
        flat = FlatObservation(self.observation_space)
        # Dict-only forms of goal_dims ("auto" -> achieved_goal, key names, {key: indices}) become flat indices; the
        # rest is checked on the flat space, the one the networks and buffers use
        goal_dims: Any = self.requested_goal["goal_dims"]
        if isinstance(goal_dims, Mapping) or (flat.is_dict and isinstance(goal_dims, str)):
            goal_dims = flat.resolve_goal_dims(goal_dims, has_goal_spec=find_goal_spec(self.env) is not None)
        goal_range: Any = self.requested_goal["goal_range"]
        dims, half_range = resolve_goal_config(flat.space, goal_dims, goal_range, self.env, infer_missing_range=True)
        if half_range is None:  # measured in the warm-up; unit half-widths meanwhile (warm-up goals steer nothing)
            self.goal_box = GoalBox(dims, np.ones(len(dims), dtype=np.float32), pending=True)
            needed = self.GOAL_RANGE_WARMUP_SEGMENTS * self.manager_period
            if self.learning_starts < needed and self.verbose >= 1:
                print(f"goal_range='auto': warm-up extended from learning_starts={self.learning_starts} to {needed} steps")
            self.learning_starts = max(self.learning_starts, needed)
        else:
            self.goal_box = GoalBox(dims, half_range)
        if worker.observation_dims is not None and max(worker.observation_dims) >= flat.dim:
            raise ValueError(
                f"worker_kwargs['observation_dims']={worker.observation_dims}: every index must lie in [0, {flat.dim - 1}]"
                f" (the flat observation: {flat.describe()})"
            )

    def _policy_constructor_kwargs(self) -> dict[str, Any]:
        """What the algorithm (not the user's ``policy_kwargs``) tells the policy; subclasses add their worker's."""
        manager = self.manager_config
        return {
            "goal_box": self.goal_box,
            "manager_period": self.manager_period,
            "manager_lr_schedule": self.manager_lr_schedule,
            "manager_ent_coef": manager.ent_coef,
            "manager_ent_coef_learning_rate": manager.ent_coef_learning_rate,
            "manager_ent_coef_max": manager.ent_coef_max,
            "manager_target_entropy": manager.target_entropy,
            "worker_observation_dims": self.worker_config.observation_dims,
        }

    def _setup_model(self) -> None:
        #: the checked options of each level (from manager_kwargs and worker_kwargs)
        self.manager_config = ManagerConfig.from_kwargs(self.manager_kwargs)
        self.worker_config = WorkerConfig.from_kwargs(self.worker_kwargs)
        self.is_goal_env = bool(getattr(self, "is_goal_env", False))
        self.worker_config.resolve_auto(self.is_goal_env)
        self.her_options = resolve_her_options(self.manager_config.her_kwargs, self.is_goal_env)
        self._setup_lr_schedule()
        self.manager_lr_schedule = FloatSchedule(self.manager_config.learning_rate)
        self.set_random_seed(self.seed)
        assert isinstance(self.action_space, spaces.Box)
        #: the flat view of the env's observations that the networks and both buffers use (identity for a Box)
        self._flat_obs = FlatObservation(self.observation_space)
        #: where achieved_goal and desired_goal sit in the flat observation (None: no hindsight on the env goal)
        self._goal_env_layout = GoalEnvLayout.from_flat(self._flat_obs) if self.her_options is not None else None
        if self.replay_buffer_class is None:
            self.replay_buffer_class = ReplayBuffer
        if self.replay_buffer is None:
            self.replay_buffer = self.replay_buffer_class(
                self.buffer_size,
                worker_observation_space(self._flat_obs.space, self.goal_box.dim),
                self.action_space,
                device=self.device,
                n_envs=self.n_envs,
                optimize_memory_usage=self.optimize_memory_usage,
                **self.replay_buffer_kwargs,
            )
        self.manager_buffer = ManagerSegmentBuffer(
            self.manager_config.buffer_size,
            obs_dim=self._flat_obs.dim,
            goal_dim=self.goal_box.dim,
            action_dim=int(np.prod(self.action_space.shape)),
            segment_length=self.manager_period,
            n_envs=self.n_envs,
            device=self.device,
            keep_infos=self.her_options is not None and self.her_options.copy_info_dict,
        )
        self.manager_buffer.env = self.env  # for the env's compute_reward (hindsight on the env goal)
        self.policy = self.policy_class(  # type: ignore[assignment]
            self.observation_space,
            self.action_space,
            self.lr_schedule,
            **self._policy_constructor_kwargs(),
            **self.policy_kwargs,
        )
        self.policy = self.policy.to(self.device)
        self._convert_train_freq()
        self._n_manager_updates = getattr(self, "_n_manager_updates", 0)
        self._manager_rounds = getattr(self, "_manager_rounds", 0)
        self._setup_rollouts()

    # ------------------------------------------------------------------ seeding
    def set_random_seed(self, seed: int | None = None) -> None:
        """Seed everything SB3 seeds, plus the warm-up goal sampler (which SB3 knows nothing of).

        :param seed: the seed.
        """
        super().set_random_seed(seed)
        self._goal_rng = np.random.default_rng(seed)

    # ------------------------------------------------------------------ training: the schedule of both levels
    def train(self, gradient_steps: int, batch_size: int = 256) -> None:
        if self.goal_box.pending:
            self._set_inferred_goal_range()
        self.policy.set_training_mode(True)
        worker_logs: list[dict[str, th.Tensor]] = []
        if self.worker_config.trainable:  # else a kept worker (worker_kwargs["trainable"]=False): the manager only
            self._update_learning_rate(level_optimizers(self.policy.worker, self.policy.worker_ent_coef))
            worker_logs = [
                self._worker_gradient_step(self._sample_worker_batch(batch_size), step) for step in range(gradient_steps)
            ]
            self._n_updates += gradient_steps
        if self.worker_config.trainable and float(self.worker_config.hindsight_fraction) > 0:
            self.logger.record("train/worker_hindsight_rows", self._n_hindsight_rows(batch_size))

        # gradient_steps = -1: one manager update per manager transition collected since the last round (HIRO)
        gradient_steps, self._manager_rounds = self.manager_config.gradient_steps, self._manager_rounds + 1
        if gradient_steps < 0:
            n_manager = self._new_manager_transitions
        else:
            n_manager = gradient_steps if self._manager_rounds % self.manager_config.train_freq == 0 else 0
        self._new_manager_transitions = 0
        manager_logs: list[dict[str, th.Tensor]] = []
        if n_manager > 0 and self.manager_buffer.size() > 0:
            manager_lr = self.manager_lr_schedule(self._current_progress_remaining)
            for optimizer in level_optimizers(self.policy.manager, self.policy.manager_ent_coef):
                update_learning_rate(optimizer, manager_lr)
            manager_logs = [self._manager_gradient_step() for _ in range(n_manager)]
            self._n_manager_updates += n_manager
            self.logger.record("train/manager_learning_rate", manager_lr)

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/manager_n_updates", self._n_manager_updates, exclude="tensorboard")
        for key, value in mean_logs(worker_logs).items():
            self.logger.record(f"train/worker_{key}", value)
        if manager_logs:
            averaged = mean_logs(manager_logs)
            if "relabel_rate" in averaged:
                self._relabel_rate_buffer.append(averaged.pop("relabel_rate"))
            for key, value in averaged.items():
                self.logger.record(f"train/manager_{key}", value)

    # ------------------------------------------------------------------ training: one gradient step of each level
    def _worker_gradient_step(self, batch: Any, step: int) -> dict[str, th.Tensor]:
        """One gradient step of the worker on a replay batch (SAC or DDPG, per subclass).

        :param batch: SB3 ``ReplayBufferSamples`` of worker transitions.
        :param step: index of this step within the current training round.
        """
        raise NotImplementedError

    def _n_hindsight_rows(self, batch_size: int) -> int:
        return hindsight_row_count(float(self.worker_config.hindsight_fraction), batch_size, self.manager_buffer.size())

    def _sample_worker_batch(self, batch_size: int) -> ReplayBufferSamples:
        """A worker minibatch: ``batch_size`` rows of the worker buffer, of which ``hindsight_fraction`` are replaced
        by hindsight transitions built from the manager buffer's segments (HER "future", HAC)."""
        n_hindsight = self._n_hindsight_rows(batch_size)
        if n_hindsight == 0:
            return self.replay_buffer.sample(batch_size)  # the plain algorithm's batch, with the same random draws
        return append_hindsight_rows(
            self.replay_buffer.sample(batch_size - n_hindsight),
            self.manager_buffer,
            n_hindsight,
            self.policy.worker_input_np,
            self.goal_box.dims,
            reward_scale=self.worker_config.intrinsic_reward_scale,
            cut_at_termination=not self.worker_config.bootstraps_through_termination,
            gamma=self.gamma,
        )

    def _sample_manager_rows(self, buffer: ManagerSegmentBuffer, n: int) -> tuple[ManagerSamples | None, int]:
        """``n`` manager transitions of ``buffer``: sliding windows or stored segments, per ``manager_kwargs``, with
        hindsight on the env goal for a share of the online ones (``her_kwargs``).

        :return: the transitions (None for n = 0) and how many of them have a hindsight env goal.
        """
        if n == 0:
            return None, 0
        if self.manager_config.sliding_windows:
            rows, offsets = buffer.sample_window_starts(n)
            arrays = buffer.get_window_arrays(rows, offsets, self.goal_box.dims)
        else:
            rows = buffer.sample_rows(n)  # the plain algorithm's batch and random draws
            offsets = np.zeros_like(rows)
            arrays = buffer.get_arrays(rows)
        n_her = 0
        # demonstration windows (Box envs only) keep their goals; without HER nothing else is drawn or computed
        if self.her_options is not None and buffer is self.manager_buffer:
            assert self._goal_env_layout is not None
            arrays, n_her = relabel_env_goals(
                arrays, buffer, rows, offsets, self.her_options, self._goal_env_layout, self.manager_config.reward_scale
            )
        return buffer.to_tensors(arrays), n_her

    def _manager_gradient_step(self) -> dict[str, th.Tensor]:
        """Sample manager transitions, relabel their goals for the current worker, and take one SAC step."""
        manager, n_demos = self.manager_config, self.manager_buffer.n_demo_rows(self.manager_config.batch_size)
        data, n_her = self._sample_manager_rows(self.manager_buffer, manager.batch_size - n_demos)
        if n_demos > 0:  # demonstration windows (load_demonstrations) after the online ones
            demos, _ = self._sample_manager_rows(self.manager_buffer.demos, n_demos)  # type: ignore[arg-type]
            assert demos is not None
            data = demos if data is None else ManagerSamples(*(th.cat(pair) for pair in zip(data, demos)))
        assert data is not None
        goals, logs = data.goals, {}
        if manager.relabel == "hiro":
            goals = relabel_samples(data, self.goal_box, self.policy.worker_log_likelihood, manager)
        elif manager.relabel == "hac":
            goals = hindsight_action_goals(data, self.goal_box)
        if manager.relabel:
            logs["relabel_rate"] = (goals != data.goals).any(dim=1).float().mean()
        if self.her_options is not None:
            logs["her_rate"] = th.tensor(n_her / manager.batch_size)
        # The manager's SAC acts in [-1, 1]; goals are stored in goal units
        batch = TransitionBatch(
            data.observations, goals / self.policy.goal_range_t, data.next_observations, data.dones, data.rewards
        )
        logs.update(sac_update(self.policy.manager, self.policy.manager_ent_coef, batch, manager.gamma, manager.tau))
        return logs

    def learn(
        self: SelfHierarchical,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str | None = None,
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfHierarchical:
        """SB3's ``learn``; the TensorBoard run is named after the algorithm (``HierarchicalSAC_1``) unless given."""
        tb_log_name = type(self).__name__ if tb_log_name is None else tb_log_name
        return super().learn(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps, progress_bar)

    # ------------------------------------------------------------------ evaluation-time acting
    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: HierarchyState | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
        manager_deterministic: bool | None = None,
    ) -> tuple[np.ndarray, HierarchyState]:
        """Act with goals carried in ``state`` (never the training goals), as ``evaluate_policy`` expects; see
        :meth:`~sb3_hier.common.policies.HierarchicalPolicy.predict` (``manager_deterministic=False`` with
        ``deterministic=True`` samples sub-goals for a deterministic worker)."""
        return self.policy.predict(observation, state, episode_start, deterministic, manager_deterministic)

    # ------------------------------------------------------------------ save / load
    def load_worker(self, source: Any) -> bool:
        """Copy the worker of another hierarchical model into this one (skill reuse, :mod:`~sb3_hier.common.worker_transfer`):
        its networks and, when both learn it, its entropy coefficient. With ``worker_kwargs=dict(trainable=False)``
        it is then kept as it is while the manager learns.

        :param source: a ``HierarchicalSAC`` / ``HierarchicalDDPG`` model, a saved model's zip or a run folder.
        :return: whether the entropy coefficient was copied.
        :raises ValueError: when the two workers' inputs, actions or networks differ (naming what differs).
        """
        return copy_worker(self, source)

    def _excluded_save_params(self) -> list[str]:
        return [
            *super()._excluded_save_params(),
            "manager_buffer",
            "manager_lr_schedule",
            "manager_config",
            "worker_config",
            "_goal_rng",
            "_flat_obs",
            "her_options",
            "_goal_env_layout",
        ]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        # Entropy coefficients live inside `policy` (policy.pth); their optimizers are listed explicitly, because a
        # module or optimizer missing here is silently re-initialised by load().
        state_dicts = ["policy"]
        for level in ("manager", "worker"):
            state_dicts += [f"policy.{level}.actor.optimizer", f"policy.{level}.critic.optimizer"]
            ent_coef = getattr(self.policy, f"{level}_ent_coef")
            if ent_coef is not None and ent_coef.optimizer is not None:
                state_dicts.append(f"policy.{level}_ent_coef.optimizer")
        return state_dicts, []

    def save_replay_buffer(self, path: str | pathlib.Path | io.BufferedIOBase) -> None:
        """Save both levels' replay buffers (worker and manager, incl. unfinished segments) in one pickle.

        :param path: file to write (``.pkl`` is added by SB3 when missing).
        """
        save_buffer_pair(path, self.replay_buffer, self.manager_buffer, self.verbose)

    def load_replay_buffer(self, path: str | pathlib.Path | io.BufferedIOBase, truncate_last_traj: bool = True) -> None:
        """Load both replay buffers written by :meth:`save_replay_buffer`.

        :param path: the pickle file.
        :param truncate_last_traj: unused (kept for SB3's signature; there is no HER buffer here).
        """
        expected = {"obs_dim": self._flat_obs.dim, "goal_dim": self.goal_box.dim, "segment_length": self.manager_period}
        worker, manager = load_buffer_pair(path, {**expected, "n_envs": self.n_envs}, self.verbose)
        worker.device = manager.device = self.device
        manager.env = self.env  # not pickled: the env of this model computes the hindsight rewards
        self.replay_buffer, self.manager_buffer = worker, manager
        # Segments left open in the file belong to episodes of the old env run: goals are drawn afresh for every env
        self._reset_training_goals()
