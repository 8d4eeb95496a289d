"""What both hierarchical algorithms share: setup, the rollout hooks, the training schedule of both levels, save/load.

The data path (seed paper §3, HIRO §3)::

    env obs s ──► manager (every c steps, per env) ──► sub-goal g ──► worker(s ⊕ g) ──► env action a
    worker transition (s ⊕ g, a, r_int, s' ⊕ h(s, g, s'))        → worker buffer (SB3 ReplayBuffer)
    manager segment (s_t, g_t, ΣR, s_{t+k}, done, s_t.., a_t..)  → manager buffer (ManagerSegmentBuffer)
    train: worker ← its update (SAC or DDPG);  manager ← relabel(g_t) → SAC update

SB3's own ``collect_rollouts``/``learn`` loop drives everything: only ``_sample_action`` (pick goals, then worker
actions) and ``_store_transition`` (goal transition, intrinsic reward, segments) are hierarchical. Subclasses supply
the worker's gradient step (:meth:`HierarchicalOffPolicyAlgorithm._worker_gradient_step`).

The pieces it puts together live in their own modules: the argument checks (:mod:`~sb3_hier.common.validation`),
when the manager acts, shared with ``predict`` (:mod:`~sb3_hier.common.clock`), the goal space and its equations
(:mod:`~sb3_hier.common.goals`), the manager's buffer (:mod:`~sb3_hier.common.buffers`), the off-policy correction
(:mod:`~sb3_hier.common.relabel`), worker hindsight (:mod:`~sb3_hier.common.hindsight`), the gradient steps
(:mod:`~sb3_hier.common.updates`, :mod:`~sb3_hier.common.fused_sac`) and the optional overlap of env steps and
updates (:mod:`~sb3_hier.common.overlap`).
"""

from __future__ import annotations

import io
import pathlib
from collections import deque
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import maybe_make_env
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import load_from_pkl, save_to_pkl
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, ReplayBufferSamples, Schedule
from stable_baselines3.common.utils import FloatSchedule, safe_mean, update_learning_rate
from stable_baselines3.common.vec_env import VecEnv
from torch import nn

from sb3_hier.common.buffers import ManagerSamples, ManagerSegmentBuffer
from sb3_hier.common.clock import manager_decision_due
from sb3_hier.common.fused_sac import fused_levels, fused_sac_update
from sb3_hier.common.goals import (
    default_subgoal_tolerance,
    find_goal_spec,
    goal_transition,
    infer_goal_range,
    intrinsic_reward,
    resolve_goal_config,
)
from sb3_hier.common.hindsight import append_hindsight_rows, hindsight_row_count
from sb3_hier.common.overlap import CoreSharing, EnvAnswered, OverlappedTrainingVecEnv
from sb3_hier.common.policies import HierarchicalPolicy, HierarchyState, worker_observation_space
from sb3_hier.common.relabel import RelabelCache, relabel_goals
from sb3_hier.common.spaces import FlatObservation
from sb3_hier.common.updates import EntropyCoefficient, TransitionBatch, mean_logs, sac_update
from sb3_hier.common.validation import (
    check_hierarchy_arguments,
    check_policy_alias,
    check_spaces,
    resolve_worker_hidden_dims,
)

SelfHierarchical = TypeVar("SelfHierarchical", bound="HierarchicalOffPolicyAlgorithm")


class HierarchicalOffPolicyAlgorithm(OffPolicyAlgorithm):
    """Two-level off-policy agent: a SAC manager setting relative sub-goals every ``manager_period`` steps for a worker.

    Arguments without the ``manager_`` prefix are the worker's and mean what they mean in SB3's ``SAC``
    (``learning_rate``, ``buffer_size``, ``batch_size``, ``tau``, ``gamma``, ``train_freq``, ``gradient_steps``, …).
    Defaults are the seed paper's Table 1 except where the experiments of ``docs/benchmarks.md`` §2 chose otherwise:
    the manager trains as often as the worker (``manager_gradient_steps=1``, lr 3e-4, not 1 step per transition at
    1e-4), its α has its own faster optimizer and a target entropy of 0, and the worker bootstraps through env
    termination (HIRO). ``zoo_configs/table1/`` keeps the paper's values.

    :param policy: ``"MlpPolicy"`` (Box observations), ``"MultiInputPolicy"`` (Dict observations; the same class)
        or a :class:`~sb3_hier.common.policies.HierarchicalPolicy` subclass.
    :param env: the environment or its registered id: ``Box`` actions, and observations that are a 1-D ``Box`` or a
        ``Dict`` of 1-D ``Box`` entries (e.g. a gymnasium-robotics ``GoalEnv``; see :mod:`sb3_hier.common.spaces`).
    :param goal_dims: observation indices a sub-goal is a relative change of; ``"auto"`` reads the env's
        ``goal_spec`` (all sb3_hier envs have one), else, on a Dict space, takes its ``achieved_goal`` entry. On a Dict
        space indices address the entries concatenated in the space's key order (``FlatObservation(space).describe()``
        shows the layout), and a key name (e.g. ``"achieved_goal"``) stands for that entry's indices.
    :param goal_range: half-widths of the goal box (a float for all dims, or one per dim). ``"auto"`` reads the env's
        ``goal_spec`` when it covers ``goal_dims``; otherwise it is inferred from the warm-up: each warm-up segment
        holds one random action for its c steps, and the range is twice the 99th percentile of how far each goal dim
        moved over a segment (:func:`~sb3_hier.common.goals.infer_goal_range`). The warm-up then lasts at least
        ``GOAL_RANGE_WARMUP_SEGMENTS`` × c steps; the inferred range is printed (``verbose >= 1``), logged as
        ``train/goal_range_mean`` and saved with the model.
    :param manager_period: the paper's c: env steps between two manager decisions (it also acts at episode start).
    :param learning_rate: the worker's learning rate (Table 1: 3e-4).
    :param buffer_size: the worker's replay buffer size (1e6).
    :param learning_starts: env steps of uniform random goals and actions before training starts.
    :param batch_size: the worker's minibatch size (256).
    :param tau: the worker's Polyak coefficient (0.005).
    :param gamma: the worker's discount (0.99).
    :param train_freq: how often the worker trains, as in SB3 (``1`` or ``(1, "step")``).
    :param gradient_steps: worker gradient steps per training round (-1: as many as env steps collected).
    :param action_noise: extra exploration noise on the worker's scaled actions.
    :param manager_learning_rate: the manager's learning rate (3e-4; Table 1: 1e-4).
    :param manager_buffer_size: manager transitions kept (2e5).
    :param manager_batch_size: the manager's minibatch size (128).
    :param manager_gamma: discount per manager transition (0.99).
    :param manager_tau: the manager's Polyak coefficient (0.005).
    :param manager_gradient_steps: manager gradient steps per training round (default 1: as many as the worker's,
        i.e. c per manager transition); -1 = one per manager transition collected since the last round, i.e. one
        every c env steps per env, as HIRO trains it. HIRO's rate is too slow for budgets of 10⁴–10⁵ steps: the
        manager's values never learn from the episodes its exploration solves (docs/benchmarks.md §2).
    :param manager_ent_coef: the manager's entropy coefficient. Default ``"auto_0.1"``: learned (the right
        temperature depends on the task's reward scale), starting at 0.1 because the manager's reward is scaled by
        ``manager_reward_scale`` = 0.1 — the effective temperature α / scale then starts at SB3's default of 1. With
        SB3's plain ``"auto"`` (α₀ = 1) and lr 1e-4, α stays near 1 for the first 10⁵ steps and swamps rewards of
        size 0.1 (a sparse point-mass manager then stays uniform).
    :param manager_ent_coef_learning_rate: Adam learning rate of the manager's learned α (default 3e-3; ``None``:
        the manager's learning rate, as SB3 does for one level). With one manager transition per c steps, α at the
        manager's rate barely moves (0.0975 → 0.087 in 15k steps).
    :param manager_ent_coef_max: upper bound of the manager's learned α (default ``None``: unbounded, as SB3). When
        the manager wants goals beyond ``goal_range`` its tanh saturates on some states, their log π is large, the
        batch's mean entropy stays below target and α runs away (0.08 → 300 on torque Reach, → 2 on Lift in 20k
        steps), after which the entropy bonus swamps the reward. The bound keeps α at an exploring but sane
        temperature (docs/benchmarks.md §3f).
    :param manager_target_entropy: target entropy of the manager's learned α, in its [-1, 1] goal units (default
        0.0; ``"auto"`` = −goal_dim as in SB3). The higher target keeps the manager exploring sub-goals longer.
    :param manager_reward_scale: R = scale × Σ env rewards over the segment. Default 0.1 (HIRO): the sum over c = 10
        steps is then on the scale of one env reward, so the manager's Q-values and losses stay comparable to a flat
        agent's whatever c is.
    :param manager_sliding_windows: train the manager on c-step windows that start at every env step, not only at its
        decisions: about c times more high-level transitions from the same experience; each window is relabeled by
        the off-policy correction like any manager transition. A window starting j steps after a decision takes the
        rest of that segment and the first j steps of the same env's next one (cut at an episode end), is paid the
        scaled sum of its env rewards and starts from the goal the worker was pursuing at its first step,
        g + s_t − s_{t+j} (:meth:`~sb3_hier.common.buffers.ManagerSegmentBuffer.get_windows`). Off by default
        (``False``: the manager's minibatch, and every random draw, are those of the plain algorithm) until measured.
    :param intrinsic_reward_scale: the worker's reward is ``scale × −‖s + g − s'‖``.
    :param worker_env_reward_weight: fraction of the env reward added to the worker's reward (default 0: pure HIRO).
    :param worker_hindsight_fraction: fraction of every worker minibatch replaced by hindsight transitions
        (:mod:`sb3_hier.common.hindsight`): HER's "future" strategy restricted to the manager segment, as HAC's
        hindsight goal transitions. A step i of a stored segment (read from the manager buffer) is relabeled with
        the change achieved at a later step j of the same segment, j uniform in (i, k]: g_i = s_j − s_i on the goal
        dims, paid ``intrinsic_reward_scale`` × −‖s_j − s_{i+1}‖. ``worker_env_reward_weight`` is not applied to
        these rows (the manager buffer keeps only the segment's summed reward, not the per-step env rewards). A float
        in [0, 1); off by default (0.0: the minibatch, and every random draw, are those of the plain algorithm);
        results in docs/benchmarks.md §2.
    :param relabel: apply the off-policy correction to sampled manager transitions.
    :param relabel_samples: Gaussian candidates around the achieved change (8 in HIRO: 10 candidates in all).
    :param relabel_threshold: relabel only when the stored goal's mean per-step log-likelihood of the recorded
        actions is below this (the seed's variant); ``None`` always takes the argmax, as HIRO.
    :param relabel_max_age: reuse a sampled manager transition's relabeled goal while it was chosen at most this many
        worker gradient steps ago (:class:`~sb3_hier.common.relabel.RelabelCache`), instead of relabeling every
        sampled transition under the current worker (default ``None``: always afresh, as HIRO). Relabeling is most of
        the hierarchy's cost per step when the manager trains every env step (docs/benchmarks.md §2e); the argmax over
        a few candidates changes slowly with the worker. Measured: the step 2.2× cheaper at 256×256, but the U-maze learned
        on 4 of 6 seeds (N = 1000) and 3 of 4 (N = 100) against 6 of 6 without it, hence off by default.
        ``train/manager_relabel_cache_hits`` logs the reused fraction.
    :param subgoal_tolerance: distance under which a sub-goal counts as reached (``rollout/subgoal_reached`` and
        ``replan_on_subgoal_reached``; default: 10% of ‖goal_range‖).
    :param worker_bootstraps_through_termination: the worker's TD target ignores the env's ``terminated`` (default,
        HIRO: the worker's task — reach g — does not end when the env's episode does); ``False`` cuts it there as
        flat SAC does.
    :param replan_on_subgoal_reached: the manager acts as soon as the worker is within ``subgoal_tolerance`` of its
        sub-goal, not only every ``manager_period`` steps (the segment is then shorter than c).
    :param random_subgoal_steps: for the first this many env steps the manager's sub-goals are drawn uniformly from
        the goal box (as in the warm-up), while both levels already train from ``learning_starts`` on: the worker
        learns to reach goals everywhere and the manager's critic learns from a random manager's wide exploration
        before its own policy takes over (default 0: the manager acts from ``learning_starts``).
    :param hide_goal_dims_from_worker: zero the goal dims' absolute values in the worker's input (HIRO's
        ``ZERO_OBS``): the worker sees only where to go relative to itself, so what it learns transfers across the
        state space.
    :param worker_hidden_dims: further observation dims zeroed in the worker's input (default ``None``: none), as flat
        indices or, on a Dict space, key names standing for a whole entry (``FlatObservation(space).describe()``
        shows the layout). Where the goal dims are not the only copy of the absolute position, ``ZERO_OBS`` needs
        this too: a gymnasium-robotics PointMaze repeats the ball's position in ``observation[0:2]`` and shows the
        env's goal in ``desired_goal``, e.g. ``worker_hidden_dims=["desired_goal", 4, 5]`` with
        ``hide_goal_dims_from_worker=True`` leaves the worker the ball's velocity and its relative sub-goal.
    :param overlap_updates_with_env: run each round of gradient steps while the vec env computes the next step
        (``step_async`` → updates → ``step_wait``) instead of after it. The action of that step is then chosen by
        the networks from before the round (one update stale); the number and content of updates are unchanged.
        It only saves time when the env steps in another process (``SubprocVecEnv``); off by default. There, the
        round runs on one torch thread while the env process computes and takes all threads back as soon as the env
        has answered (the pipes are polled after every layer of the update), so the two never fight over the cores.
    :param fused_updates: compute the SAC levels' gradients in closed form (:mod:`sb3_hier.common.fused_sac`)
        instead of with autograd: the same numbers to float32 rounding. Opt-in: ``False`` (default) is the autograd
        step of :mod:`sb3_hier.common.updates`, which measured faster on CPU once the closed form stopped calling
        private torch kernels (docs/benchmarks.md §1d). ``"auto"`` uses the closed form for every SAC level that is a
        plain ReLU MLP; ``True`` requires it (``ValueError`` otherwise). The relabeling's log-likelihood does not
        depend on it (see :mod:`sb3_hier.hsac`). Not the policy's ``fused_optimizers`` (``policy_kwargs``), which
        picks torch's fused Adam kernel for the optimizer step of either path (the names stay as they are, so that
        saved models and configs keep loading).
    :param replay_buffer_class: the worker's replay buffer class (SB3 ``ReplayBuffer`` by default).
    :param replay_buffer_kwargs: its extra kwargs.
    :param optimize_memory_usage: SB3's memory-efficient worker buffer.
    :param policy_kwargs: policy kwargs: ``net_arch`` and ``activation_fn`` of both levels, ``manager_kwargs`` and
        ``worker_kwargs`` for per-level overrides.
    :param stats_window_size: episodes averaged in the rollout logs.
    :param tensorboard_log: TensorBoard log folder.
    :param verbose: 0 silent, 1 info, 2 debug.
    :param seed: seed of all random generators (torch, numpy, the envs, action and goal sampling).
    :param device: torch device.
    :param _init_setup_model: build the networks now (``False`` only inside ``load``).
    """

    #: complete warm-up segments a ``goal_range="auto"`` inference waits for (the warm-up is extended to cover them)
    GOAL_RANGE_WARMUP_SEGMENTS: ClassVar[int] = 50

    policy: HierarchicalPolicy
    replay_buffer: ReplayBuffer
    manager_buffer: ManagerSegmentBuffer
    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {}  # type: ignore[misc]

    def __init__(
        self,
        policy: str | type[HierarchicalPolicy],
        env: GymEnv | str | None,
        goal_dims: str | list[int] | np.ndarray = "auto",
        goal_range: str | float | list[float] | np.ndarray = "auto",
        manager_period: int = 10,
        learning_rate: float | Schedule = 3e-4,
        buffer_size: int = 1_000_000,
        learning_starts: int = 100,
        batch_size: int = 256,
        tau: float = 0.005,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 1,
        gradient_steps: int = 1,
        action_noise: ActionNoise | None = None,
        manager_learning_rate: float | Schedule = 3e-4,
        manager_buffer_size: int = 200_000,
        manager_batch_size: int = 128,
        manager_gamma: float = 0.99,
        manager_tau: float = 0.005,
        manager_gradient_steps: int = 1,
        manager_ent_coef: float | str = "auto_0.1",
        manager_ent_coef_learning_rate: float | None = 3e-3,
        manager_ent_coef_max: float | None = None,
        manager_target_entropy: float | str = 0.0,
        manager_reward_scale: float = 0.1,
        manager_sliding_windows: bool = False,
        intrinsic_reward_scale: float = 1.0,
        worker_env_reward_weight: float = 0.0,
        worker_hindsight_fraction: float = 0.0,
        relabel: bool = True,
        relabel_samples: int = 8,
        relabel_threshold: float | None = None,
        relabel_max_age: int | None = None,
        subgoal_tolerance: float | None = None,
        worker_bootstraps_through_termination: bool = True,
        replan_on_subgoal_reached: bool = False,
        hide_goal_dims_from_worker: bool = False,
        worker_hidden_dims: list[int] | list[int | str] | None = None,
        random_subgoal_steps: int = 0,
        overlap_updates_with_env: bool = False,
        fused_updates: bool | str = False,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        optimize_memory_usage: bool = False,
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
        self.goal_dims = goal_dims
        self.goal_range = goal_range
        self.manager_period = manager_period
        self.manager_learning_rate = manager_learning_rate
        self.manager_buffer_size = manager_buffer_size
        self.manager_batch_size = manager_batch_size
        self.manager_gamma = manager_gamma
        self.manager_tau = manager_tau
        self.manager_gradient_steps = manager_gradient_steps
        self.manager_ent_coef = manager_ent_coef
        self.manager_ent_coef_learning_rate = manager_ent_coef_learning_rate
        self.manager_ent_coef_max = manager_ent_coef_max
        self.manager_target_entropy = manager_target_entropy
        self.manager_reward_scale = manager_reward_scale
        self.manager_sliding_windows = manager_sliding_windows
        self.intrinsic_reward_scale = intrinsic_reward_scale
        self.worker_env_reward_weight = worker_env_reward_weight
        self.worker_hindsight_fraction = worker_hindsight_fraction
        self.relabel = relabel
        self.relabel_samples = relabel_samples
        self.relabel_threshold = relabel_threshold
        self.relabel_max_age = relabel_max_age
        self.subgoal_tolerance = subgoal_tolerance
        self.worker_bootstraps_through_termination = worker_bootstraps_through_termination
        self.replan_on_subgoal_reached = replan_on_subgoal_reached
        self.hide_goal_dims_from_worker = hide_goal_dims_from_worker
        self.worker_hidden_dims: list[int] | list[int | str] | None = worker_hidden_dims
        self.random_subgoal_steps = random_subgoal_steps
        self.overlap_updates_with_env = overlap_updates_with_env
        self.fused_updates = fused_updates
        self._pending_training: tuple[int, int] | None = None
        if _init_setup_model:
            self._validate_configuration()
            self._setup_model()

    # ------------------------------------------------------------------ configuration and setup
    def _validate_configuration(self) -> None:
        """Check every hierarchical argument once, at construction, with errors that name the argument."""
        check_spaces(self.observation_space, self.action_space, type(self).__name__)
        check_hierarchy_arguments(self)
        flat = FlatObservation(self.observation_space)
        # Dict-only forms of goal_dims ("auto" -> achieved_goal, key names) become flat indices; the rest is checked
        # on the flat space, the one the networks and buffers use
        goal_dims = self.goal_dims
        if flat.is_dict and isinstance(goal_dims, str):
            goal_dims = flat.resolve_goal_dims(goal_dims, has_goal_spec=find_goal_spec(self.env) is not None)
        self.goal_dims, goal_range = resolve_goal_config(
            flat.space, goal_dims, self.goal_range, self.env, infer_missing_range=True
        )
        #: True until the warm-up has measured the goal range (goal_range="auto" without a spec for these dims)
        self.goal_range_pending = goal_range is None
        if goal_range is None:
            goal_range = np.ones(len(self.goal_dims), dtype=np.float32)  # provisional: warm-up goals steer nothing
            needed = self.GOAL_RANGE_WARMUP_SEGMENTS * self.manager_period
            if self.learning_starts < needed and self.verbose >= 1:
                print(f"goal_range='auto': warm-up extended from learning_starts={self.learning_starts} to {needed} steps")
            self.learning_starts = max(self.learning_starts, needed)
        self.goal_range = goal_range
        self.worker_hidden_dims = resolve_worker_hidden_dims(self.worker_hidden_dims, flat)
        for name in (
            "goal_dims",
            "goal_range",
            "manager_period",
            "manager_ent_coef",
            "ent_coef",
            "hide_goal_dims",
            "worker_hidden_dims",
            "manager_target_entropy",
            "manager_ent_coef_max",
        ):
            if name in self.policy_kwargs:
                raise ValueError(f"policy_kwargs[{name!r}] is set by the algorithm; pass {name}=... to {type(self).__name__}")

    def _policy_constructor_kwargs(self) -> dict[str, Any]:
        """What the algorithm (not the user's ``policy_kwargs``) tells the policy; subclasses add their worker's."""
        return {
            "goal_dims": self.goal_dims,
            "goal_range": self.goal_range,
            "manager_period": self.manager_period,
            "manager_lr_schedule": self.manager_lr_schedule,
            "manager_ent_coef": self.manager_ent_coef,
            "manager_ent_coef_learning_rate": self.manager_ent_coef_learning_rate,
            "manager_ent_coef_max": self.manager_ent_coef_max,
            "manager_target_entropy": self.manager_target_entropy,
            "hide_goal_dims": self.hide_goal_dims_from_worker,
            "worker_hidden_dims": getattr(self, "worker_hidden_dims", None),  # absent from models saved before it existed
            "replan_tolerance": self._replan_tolerance(),
        }

    def _replan_tolerance(self) -> float | None:
        """The distance at which the manager re-plans early (``None``: only every ``manager_period`` steps)."""
        if not self.replan_on_subgoal_reached:
            return None
        if self.subgoal_tolerance is not None and not getattr(self, "_subgoal_tolerance_is_default", False):
            return float(self.subgoal_tolerance)
        return default_subgoal_tolerance(np.asarray(self.goal_range, dtype=np.float32))

    def _setup_model(self) -> None:
        self._setup_lr_schedule()
        self.manager_lr_schedule = FloatSchedule(self.manager_learning_rate)
        self.set_random_seed(self.seed)
        assert isinstance(self.action_space, spaces.Box)
        #: the flat view of the env's observations that the networks and both buffers use (identity for a Box)
        self._flat_obs = FlatObservation(self.observation_space)
        goal_dim = len(self.goal_dims)

        if self.replay_buffer_class is None:
            self.replay_buffer_class = ReplayBuffer
        if self.replay_buffer is None:
            self.replay_buffer = self.replay_buffer_class(
                self.buffer_size,
                worker_observation_space(self._flat_obs.space, goal_dim),
                self.action_space,
                device=self.device,
                n_envs=self.n_envs,
                optimize_memory_usage=self.optimize_memory_usage,
                **self.replay_buffer_kwargs,
            )
        self.manager_buffer = ManagerSegmentBuffer(
            self.manager_buffer_size,
            obs_dim=self._flat_obs.dim,
            goal_dim=goal_dim,
            action_dim=int(np.prod(self.action_space.shape)),
            segment_length=self.manager_period,
            n_envs=self.n_envs,
            device=self.device,
        )
        if "manager_target_entropy" in self.policy_kwargs:  # a model saved before it became an algorithm argument
            self.manager_target_entropy = self.policy_kwargs.pop("manager_target_entropy")
        self.policy = self.policy_class(  # type: ignore[assignment]
            self.observation_space,
            self.action_space,
            self.lr_schedule,
            **self._policy_constructor_kwargs(),
            **self.policy_kwargs,
        )
        self.policy = self.policy.to(self.device)
        self._convert_train_freq()
        self._goal_dims_np = np.asarray(self.goal_dims, dtype=np.int64)
        self._goal_range_np = np.asarray(self.goal_range, dtype=np.float32)
        self._subgoal_tolerance_is_default = getattr(self, "_subgoal_tolerance_is_default", self.subgoal_tolerance is None)
        if self.subgoal_tolerance is None:
            self.subgoal_tolerance = default_subgoal_tolerance(self._goal_range_np)
        self._warmup_actions = np.zeros((self.n_envs, *self.action_space.shape), dtype=np.float32)
        self._fused_levels = fused_levels(self._sac_levels(), self.fused_updates)
        self._core_sharing: CoreSharing | None = None
        self._overlapped_env: OverlappedTrainingVecEnv | None = None
        self._new_manager_transitions = 0
        self._n_manager_updates = getattr(self, "_n_manager_updates", 0)
        self._subgoal_reached_buffer: deque[float] = deque(maxlen=self._stats_window_size)
        self._subgoal_remaining_buffer: deque[float] = deque(maxlen=self._stats_window_size)
        self._relabel_rate_buffer: deque[float] = deque(maxlen=self._stats_window_size)
        max_age = getattr(self, "relabel_max_age", None)  # absent from models saved before it existed
        self._relabel_cache = RelabelCache(max_age) if self.relabel and max_age is not None else None
        self._reset_training_goals()

    def _sac_levels(self) -> dict[str, nn.Module]:
        """The levels trained by SAC, by name (the manager always; subclasses add a SAC worker)."""
        return {"manager": self.policy.manager}

    # ------------------------------------------------------------------ training-time goals, seeding and the env
    def set_random_seed(self, seed: int | None = None) -> None:
        """Seed everything SB3 seeds, plus the warm-up goal sampler (which SB3 knows nothing of).

        :param seed: the seed.
        """
        super().set_random_seed(seed)
        self._goal_rng = np.random.default_rng(seed)

    def _reset_training_goals(self) -> None:
        """Training-time goals live on the algorithm, one per env; they are reset whenever ``_last_obs`` is."""
        n_envs = self.n_envs
        self._goals = np.zeros((n_envs, len(self.goal_dims)), dtype=np.float32)
        self._needs_goal = np.ones(n_envs, dtype=bool)
        self.manager_buffer.reset_pending(n_envs)

    def _setup_learn(
        self,
        total_timesteps: int,
        callback: MaybeCallback = None,
        reset_num_timesteps: bool = True,
        tb_log_name: str = "run",
        progress_bar: bool = False,
    ):
        if self._vec_normalize_env is not None:
            raise ValueError(
                f"{type(self).__name__} does not support VecNormalize yet: sub-goals are relative changes of raw "
                "observation dims. Normalise inside the env (a gymnasium ObservationWrapper) instead."
            )
        last_obs = self._last_obs
        result = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        if self._last_obs is not last_obs:  # the env was reset: every env starts a fresh episode and a fresh goal
            self._reset_training_goals()
        return result

    def set_env(self, env: GymEnv, force_reset: bool = True) -> None:
        super().set_env(env, force_reset)
        self._overlapped_env = None  # wraps the previous env
        if force_reset:
            self._reset_training_goals()

    def current_subgoals(self) -> dict[str, np.ndarray]:
        """The training-time sub-goal of every env (for visualisation while learning).

        :return: ``relative`` (g, the change still asked for) and ``target`` (s + g on the goal dims), each
            ``(n_envs, goal_dim)``; rows of envs whose manager acts at the next step hold the last goal.
        """
        assert self._last_obs is not None, "call learn() first"
        last_obs = self._flat_obs.flatten(self._last_obs)
        return {"relative": self._goals.copy(), "target": last_obs[:, self._goal_dims_np] + self._goals}

    # ------------------------------------------------------------------ rollout hooks (SB3 calls them at every env step)
    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        assert self._last_obs is not None, "self._last_obs was not set"
        obs = self._flat_obs.flatten(self._last_obs)
        warmup = self.num_timesteps < learning_starts
        random_goals = warmup or self.num_timesteps < self.random_subgoal_steps
        need = np.flatnonzero(self._needs_goal)
        if need.size > 0:
            # The manager acts at episode start and every c steps, independently in each env
            if random_goals:
                goals = self._goal_rng.uniform(
                    -self._goal_range_np, self._goal_range_np, size=(need.size, len(self.goal_dims))
                )
            else:
                with th.no_grad():
                    obs_t = th.as_tensor(obs[need], device=self.device)
                    goals = self.policy.manager_goal(obs_t, deterministic=False).cpu().numpy()
            self._goals[need] = goals
            self._needs_goal[need] = False
            self.manager_buffer.start_segment(need, obs[need], self._goals[need])

        if warmup and self.goal_range_pending:
            # one random action held for a whole segment: the warm-up then shows how far the goal dims can move in c
            # steps (what goal_range="auto" measures), not how far a random walk drifts
            for i in need:
                self._warmup_actions[i] = self.policy.scale_action(self.action_space.sample())
            scaled_action = self._warmup_actions.copy()
        elif warmup:
            scaled_action = self.policy.scale_action(np.array([self.action_space.sample() for _ in range(n_envs)]))
        else:
            with th.no_grad():
                obs_t = th.as_tensor(obs, device=self.device)
                goal_t = th.as_tensor(self._goals, device=self.device)
                scaled_action = self.policy.worker_action(obs_t, goal_t, deterministic=False).cpu().numpy()
        if action_noise is not None:
            scaled_action = np.clip(scaled_action + action_noise(), -1, 1)
        # The buffer stores the scaled action, the env gets it in its own bounds (as SB3 does)
        return self.policy.unscale_action(scaled_action), scaled_action

    def _store_transition(
        self,
        replay_buffer: ReplayBuffer,
        buffer_action: np.ndarray,
        new_obs: np.ndarray | dict[str, np.ndarray],
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        assert self._last_obs is not None
        obs = self._flat_obs.flatten(self._last_obs)
        next_obs = self._flat_obs.flatten(new_obs)  # a copy: VecEnv auto-reset put the next episode's obs there
        for i, done in enumerate(dones):
            if done and infos[i].get("terminal_observation") is not None:
                next_obs[i] = self._flat_obs.flatten(infos[i]["terminal_observation"])
        dims = self._goal_dims_np
        goals = self._goals
        next_goals = goal_transition(obs, goals, next_obs, dims)
        worker_reward = self.intrinsic_reward_scale * intrinsic_reward(obs, goals, next_obs, dims)
        if self.worker_env_reward_weight != 0.0:
            worker_reward = worker_reward + self.worker_env_reward_weight * reward
        # HIRO: the worker's episode is its goal, so env termination does not end its TD target (the next state's
        # value is still bootstrapped); truncations bootstrap either way
        worker_dones = np.zeros_like(dones) if self.worker_bootstraps_through_termination else dones
        replay_buffer.add(
            self.policy.worker_input_np(obs, goals),
            self.policy.worker_input_np(next_obs, next_goals),
            buffer_action,
            worker_reward.astype(np.float32),
            worker_dones,
            infos,
        )

        lengths = self.manager_buffer.record_step(obs, buffer_action, self.manager_reward_scale * np.asarray(reward))
        tolerance = float(self.subgoal_tolerance or 0.0)
        distance_left = np.linalg.norm(next_goals, axis=1)
        replan_tolerance = tolerance if self.replan_on_subgoal_reached else None
        segment_over = manager_decision_due(lengths, dones, next_goals, self.manager_period, replan_tolerance)
        for i in np.flatnonzero(segment_over):
            truncated = bool(dones[i]) and bool(infos[i].get("TimeLimit.truncated", False))
            terminated = bool(dones[i]) and not truncated
            self._subgoal_reached_buffer.append(float(distance_left[i] <= tolerance))
            # health: the fraction of the asked-for change still missing when the segment ends (0 = reached,
            # 1 = no progress, > 1 = moved away); goals of (almost) zero size say nothing and are skipped
            asked = float(np.linalg.norm(self.manager_buffer.pending_goal(int(i))))
            if asked > tolerance:
                self._subgoal_remaining_buffer.append(float(distance_left[i]) / asked)
            self.manager_buffer.end_segment(int(i), next_obs[i], terminated=terminated, truncated=truncated)
            self._needs_goal[i] = True
            self._new_manager_transitions += 1
        self._goals = next_goals.astype(np.float32)
        self._last_obs = new_obs  # type: ignore[assignment]

    # ------------------------------------------------------------------ training: the schedule of both levels
    def train(self, gradient_steps: int, batch_size: int = 256) -> None:
        if self.overlap_updates_with_env:
            # Deferred: OverlappedTrainingVecEnv runs it between step_async and step_wait of the next env step
            previous = self._pending_training[0] if self._pending_training else 0
            self._pending_training = (previous + gradient_steps, batch_size)
            return
        self._train(gradient_steps, batch_size)

    def _train(self, gradient_steps: int, batch_size: int = 256) -> None:
        if self.goal_range_pending:
            self._set_inferred_goal_range()
        self.policy.set_training_mode(True)
        self._update_learning_rate(self._worker_optimizers())
        worker_logs = []
        for step in range(gradient_steps):
            worker_logs.append(self._worker_gradient_step(self._sample_worker_batch(batch_size), step))
            if self._core_sharing is not None:
                self._core_sharing.poll()
        self._n_updates += gradient_steps
        if self.worker_hindsight_fraction > 0:
            self.logger.record("train/worker_hindsight_rows", self._n_hindsight_rows(batch_size))

        n_manager = self._new_manager_transitions if self.manager_gradient_steps < 0 else self.manager_gradient_steps
        self._new_manager_transitions = 0
        manager_logs: list[dict[str, th.Tensor]] = []
        if n_manager > 0 and self.manager_buffer.size() > 0:
            manager_lr = self.manager_lr_schedule(self._current_progress_remaining)
            for optimizer in self._manager_optimizers():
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

    def _set_inferred_goal_range(self) -> None:
        """Measure the goal range from the warm-up segments (``goal_range="auto"`` without a spec) and apply it."""
        if self.manager_buffer.size() == 0:
            raise RuntimeError("goal_range='auto': no complete warm-up segment to infer the goal range from")
        changes = self.manager_buffer.segment_changes(self._goal_dims_np)
        ranges = infer_goal_range(changes)
        self.goal_range = ranges
        self._goal_range_np = ranges.copy()
        self.policy.set_goal_range(ranges)
        if self._subgoal_tolerance_is_default:
            self.subgoal_tolerance = default_subgoal_tolerance(ranges)
        self.policy.replan_tolerance = self._replan_tolerance()
        self.goal_range_pending = False
        self.logger.record("train/goal_range_mean", float(np.mean(ranges)))
        if self.verbose >= 1:
            print(f"goal_range='auto': inferred {np.round(ranges, 4).tolist()} from {len(changes)} warm-up segments")

    def _worker_optimizers(self) -> list[th.optim.Optimizer]:
        worker = self.policy.worker
        optimizers = [worker.actor.optimizer, worker.critic.optimizer]
        if self.policy.worker_ent_coef is not None and self.policy.worker_ent_coef.optimizer is not None:
            optimizers.append(self.policy.worker_ent_coef.optimizer)
        return optimizers

    def _manager_optimizers(self) -> list[th.optim.Optimizer]:
        manager = self.policy.manager
        optimizers = [manager.actor.optimizer, manager.critic.optimizer]
        if self.policy.manager_ent_coef.optimizer is not None:
            optimizers.append(self.policy.manager_ent_coef.optimizer)
        return optimizers

    # ------------------------------------------------------------------ training: one gradient step of each level
    def _worker_gradient_step(self, batch: Any, step: int) -> dict[str, th.Tensor]:
        """One gradient step of the worker on a replay batch (SAC or DDPG, per subclass).

        :param batch: SB3 ``ReplayBufferSamples`` of worker transitions.
        :param step: index of this step within the current training round.
        """
        raise NotImplementedError

    def _n_hindsight_rows(self, batch_size: int) -> int:
        """Hindsight rows in a worker minibatch of ``batch_size`` (:func:`~sb3_hier.common.hindsight.hindsight_row_count`)."""
        return hindsight_row_count(self.worker_hindsight_fraction, batch_size, self.manager_buffer.size())

    def _sample_worker_batch(self, batch_size: int) -> ReplayBufferSamples:
        """A worker minibatch: ``batch_size`` rows of the worker buffer, of which ``worker_hindsight_fraction`` are
        replaced by hindsight transitions built from the manager buffer's segments (HER "future", HAC).

        :param batch_size: rows in all.
        """
        n_hindsight = self._n_hindsight_rows(batch_size)
        if n_hindsight == 0:
            return self.replay_buffer.sample(batch_size)  # the plain algorithm's batch, with the same random draws
        return append_hindsight_rows(
            self.replay_buffer.sample(batch_size - n_hindsight),
            self.manager_buffer,
            n_hindsight,
            self.policy.worker_input_np,
            self._goal_dims_np,
            reward_scale=self.intrinsic_reward_scale,
            cut_at_termination=not self.worker_bootstraps_through_termination,
            gamma=self.gamma,
        )

    def _manager_gradient_step(self) -> dict[str, th.Tensor]:
        """Sample manager transitions, relabel their goals for the current worker, and take one SAC step."""
        buffer = self.manager_buffer
        if self.manager_sliding_windows:
            rows, offsets = buffer.sample_window_starts(self.manager_batch_size)
            data = buffer.get_windows(rows, offsets, self._goal_dims_np)
        else:
            rows = buffer.sample_rows(self.manager_batch_size)  # the plain algorithm's batch and random draws
            offsets = np.zeros_like(rows)
            data = buffer.get(rows)
        goals = data.goals
        logs: dict[str, th.Tensor] = {}
        if self.relabel:
            goals = self._relabeled_goals(data, rows, offsets, logs)
            logs["relabel_rate"] = (goals != data.goals).any(dim=1).float().mean()
        # The manager's SAC acts in [-1, 1]; goals are stored in goal units
        batch = TransitionBatch(
            data.observations, goals / self.policy.goal_range_t, data.next_observations, data.dones, data.rewards
        )
        logs.update(self._sac_step("manager", self.policy.manager_ent_coef, batch, self.manager_gamma, self.manager_tau))
        return logs

    def _relabeled_goals(
        self, data: ManagerSamples, rows: np.ndarray, offsets: np.ndarray, logs: dict[str, th.Tensor]
    ) -> th.Tensor:
        """The off-policy correction's goal for every sampled transition: from the cache where a recent worker chose
        it (``relabel_max_age``), by relabeling under the current worker otherwise.

        :param data: the sampled manager transitions.
        :param rows: their buffer rows.
        :param offsets: their window offsets (0 without sliding windows).
        :param logs: gets ``relabel_cache_hits`` when the cache is on.
        """
        cache = self._relabel_cache
        if cache is None:
            return self._relabel(data, slice(None))
        buffer = self.manager_buffer
        serials = buffer.row_serials[rows]
        shape = (buffer.buffer_size, buffer.segment_length, buffer.goal_dim)
        fresh, cached = cache.lookup(rows, offsets, serials, self._n_updates, shape)
        goals = th.as_tensor(cached, device=self.device)  # a copy: the fancy index gathered it
        stale = np.flatnonzero(~fresh)
        if len(stale) > 0:
            stale_t = th.as_tensor(stale, device=self.device)
            chosen = self._relabel(data, stale_t)
            goals[stale_t] = chosen
            cache.store(rows[stale], offsets[stale], serials[stale], chosen.cpu().numpy(), self._n_updates)
        logs["relabel_cache_hits"] = th.as_tensor(float(fresh.mean()))
        return goals

    def _relabel(self, data: ManagerSamples, select: slice | th.Tensor) -> th.Tensor:
        """HIRO's argmax goal (:func:`~sb3_hier.common.relabel.relabel_goals`) for the transitions ``select`` of ``data``.

        :param data: the sampled manager transitions.
        :param select: which of them (a slice or an index tensor).
        """
        dims = self.policy.goal_dims_t
        return relabel_goals(
            data.goals[select],
            data.observations[select][:, dims],
            data.next_observations[select][:, dims],
            data.segment_observations[select],
            data.segment_actions[select],
            data.segment_mask[select],
            dims,
            self.policy.goal_range_t,
            self._relabel_log_likelihood,
            n_samples=self.relabel_samples,
            threshold=self.relabel_threshold,
        ).goals

    def _relabel_log_likelihood(self, worker_obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """The current worker's log π_w(a | s ⊕ g) that the off-policy correction maximises.

        :param worker_obs: observations concatenated with goals, ``(N, obs_dim + goal_dim)``.
        :param actions: recorded scaled actions, ``(N, act_dim)``.
        """
        # the worker is scored on the input it acts on (with the dims hidden from it zeroed)
        return self._worker_log_likelihood(self.policy.hide_from_worker_t(worker_obs), actions)

    def _worker_log_likelihood(self, worker_input: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """log π_w(a | input) on the worker's own input; subclasses may compute it faster.

        :param worker_input: what the worker sees, ``(N, obs_dim + goal_dim)``.
        :param actions: recorded scaled actions, ``(N, act_dim)``.
        """
        return self.policy.worker_log_likelihood(worker_input, actions)

    def _sac_step(
        self, level: str, ent_coef: EntropyCoefficient, batch: Any, gamma: float, tau: float, update_target: bool = True
    ) -> dict[str, th.Tensor]:
        """One SAC gradient step of ``level`` ("manager" or "worker"): the closed-form one where it applies."""
        policy = self._sac_levels()[level]
        update = fused_sac_update if level in self._fused_levels else sac_update
        poll = self._core_sharing.poll if self._core_sharing is not None else None
        return update(policy, ent_coef, batch, gamma, tau, update_target, poll)  # type: ignore[arg-type]

    # ------------------------------------------------------------------ overlap_updates_with_env (common/overlap.py)
    def collect_rollouts(self, env: VecEnv, *args: Any, **kwargs: Any):  # type: ignore[override]
        if self.overlap_updates_with_env:
            # One wrapper per env, not per call: building one asks every env process for its render_mode
            if self._overlapped_env is None or self._overlapped_env.venv is not env:
                self._overlapped_env = OverlappedTrainingVecEnv(env, self.run_pending_training)
            env = self._overlapped_env
        return super().collect_rollouts(env, *args, **kwargs)

    def run_pending_training(self, env_answered: EnvAnswered | None = None) -> None:
        """Run the gradient steps deferred by ``overlap_updates_with_env`` (called while the env steps).

        :param env_answered: tells whether the env process has sent its step back. When given (``SubprocVecEnv``),
            the steps run on one torch thread while the env process needs the other core, then on all of them.
        """
        if self._pending_training is None:
            return
        gradient_steps, batch_size = self._pending_training
        self._pending_training = None
        self._core_sharing = CoreSharing(env_answered) if env_answered is not None else None
        try:
            self._train(gradient_steps, batch_size)
        finally:
            if self._core_sharing is not None:
                self._core_sharing.release()
            self._core_sharing = None
        self.policy.set_training_mode(False)  # back to acting mode for the next action selection

    # ------------------------------------------------------------------ logs and evaluation-time acting
    def dump_logs(self) -> None:
        if self._subgoal_reached_buffer:
            self.logger.record("rollout/subgoal_reached", safe_mean(list(self._subgoal_reached_buffer)))
        if self._subgoal_remaining_buffer:
            self.logger.record("rollout/subgoal_remaining", safe_mean(list(self._subgoal_remaining_buffer)))
        if self._relabel_rate_buffer:
            self.logger.record("rollout/relabel_rate", safe_mean(list(self._relabel_rate_buffer)))
        super().dump_logs()

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: HierarchyState | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
        manager_deterministic: bool | None = None,
    ) -> tuple[np.ndarray, HierarchyState]:
        """Act with goals carried in ``state`` (never the training goals), as ``evaluate_policy`` expects.

        :param observation: the observation(s).
        :param state: the state returned by the previous call, or ``None`` at the start.
        :param episode_start: per env, whether this observation starts an episode (the manager then acts).
        :param deterministic: deterministic actions (the worker, and the manager unless ``manager_deterministic``).
        :param manager_deterministic: deterministic sub-goals (``None``: as ``deterministic``); ``False`` with
            ``deterministic=True`` samples sub-goals for a deterministic worker.
        :return: actions and the next state; ``policy.subgoal_from_state(state)`` gives the current sub-goal.
        """
        return self.policy.predict(observation, state, episode_start, deterministic, manager_deterministic)

    # ------------------------------------------------------------------ save / load
    def _excluded_save_params(self) -> list[str]:
        return [
            *super()._excluded_save_params(),
            "manager_buffer",
            "manager_lr_schedule",
            "_goals",
            "_needs_goal",
            "_goal_rng",
            "_subgoal_reached_buffer",
            "_subgoal_remaining_buffer",
            "_relabel_rate_buffer",
            "_relabel_cache",
            "_pending_training",
            "_fused_levels",
            "_core_sharing",
            "_overlapped_env",
            "_warmup_actions",
            "_flat_obs",
        ]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        # Entropy coefficients live inside `policy` (policy.pth); their optimizers are listed explicitly, because a
        # module or optimizer missing here is silently re-initialised by load().
        state_dicts = [
            "policy",
            "policy.manager.actor.optimizer",
            "policy.manager.critic.optimizer",
            "policy.worker.actor.optimizer",
            "policy.worker.critic.optimizer",
        ]
        if self.policy.manager_ent_coef.optimizer is not None:
            state_dicts.append("policy.manager_ent_coef.optimizer")
        if self.policy.worker_ent_coef is not None and self.policy.worker_ent_coef.optimizer is not None:
            state_dicts.append("policy.worker_ent_coef.optimizer")
        return state_dicts, []

    def save_replay_buffer(self, path: str | pathlib.Path | io.BufferedIOBase) -> None:
        """Save both levels' replay buffers (worker and manager, incl. unfinished segments) in one pickle.

        :param path: file to write (``.pkl`` is added by SB3 when missing).
        """
        save_to_pkl(path, {"worker": self.replay_buffer, "manager": self.manager_buffer}, self.verbose)

    def load_replay_buffer(self, path: str | pathlib.Path | io.BufferedIOBase, truncate_last_traj: bool = True) -> None:
        """Load both replay buffers written by :meth:`save_replay_buffer`.

        :param path: the pickle file.
        :param truncate_last_traj: unused (kept for SB3's signature; there is no HER buffer here).
        """
        data = load_from_pkl(path, self.verbose)
        if not isinstance(data, dict) or set(data) != {"worker", "manager"}:
            raise ValueError(
                f"{path} is not a {type(self).__name__} replay buffer file (expected the worker and manager buffers "
                "written by save_replay_buffer)"
            )
        worker, manager = data["worker"], data["manager"]
        if not isinstance(worker, ReplayBuffer) or not isinstance(manager, ManagerSegmentBuffer):
            raise TypeError(f"{path}: unexpected buffer types {type(worker).__name__}, {type(manager).__name__}")
        if manager.obs_dim != self._flat_obs.dim or manager.goal_dim != len(self.goal_dims):
            raise ValueError(
                f"{path}: the buffers hold observations of size {manager.obs_dim} and goals of size {manager.goal_dim}; "
                f"this model's are {self._flat_obs.dim} ({self._flat_obs.describe()}) and {len(self.goal_dims)}"
            )
        if manager.segment_length != self.manager_period or manager.n_envs != self.n_envs:
            raise ValueError(
                f"{path}: the manager buffer was written with manager_period={manager.segment_length}, n_envs="
                f"{manager.n_envs}; this model has manager_period={self.manager_period}, n_envs={self.n_envs}"
            )
        worker.device = self.device
        manager.device = self.device
        self.replay_buffer, self.manager_buffer = worker, manager
        # Segments left open in the file belong to episodes of the old env run; the next learn() resets the env
        # (or continues it, then goals are re-drawn for every env)
        self._reset_training_goals()

    def learn(
        self: SelfHierarchical,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "run",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfHierarchical:
        super().learn(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps, progress_bar)
        self.run_pending_training()  # the last deferred round, so learn() does exactly the updates SB3 would
        return self
