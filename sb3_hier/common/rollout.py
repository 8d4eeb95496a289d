"""The rollout hooks of a hierarchical agent: SB3 calls them at every env step of its own ``collect_rollouts``.

``_sample_action`` lets the manager pick a sub-goal where one is due (at episode start and every c steps, per env)
and the worker act on observation ⊕ goal; ``_store_transition`` moves the goal with the state (g' = s + g − s'),
pays the worker its intrinsic reward, stores the worker transition in SB3's replay buffer and the manager's
segment in the manager buffer. Training-time goals live here, one per env, never in ``predict``'s state, so an
``EvalCallback`` cannot corrupt them.
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING, Any

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback
from stable_baselines3.common.utils import safe_mean

from sb3_hier.common.clock import manager_decision_due
from sb3_hier.common.goals import goal_transition, infer_goal_range, intrinsic_reward
from sb3_hier.common.validation import check_finite_rows

if TYPE_CHECKING:
    from sb3_hier.common.buffers import ManagerSegmentBuffer
    from sb3_hier.common.config import ManagerConfig, WorkerConfig
    from sb3_hier.common.goals import GoalBox
    from sb3_hier.common.policies import HierarchicalPolicy
    from sb3_hier.common.spaces import FlatObservation


class HierarchicalRollouts:
    """Mixin of :class:`~sb3_hier.common.hierarchy.HierarchicalOffPolicyAlgorithm` (before SB3's
    ``OffPolicyAlgorithm`` in its bases): the per-step hooks and the training-time goals."""

    policy: HierarchicalPolicy
    manager_buffer: ManagerSegmentBuffer
    manager_config: ManagerConfig
    worker_config: WorkerConfig
    goal_box: GoalBox
    manager_period: int
    n_envs: int
    num_timesteps: int
    device: th.device
    action_space: Any
    logger: Any
    _last_obs: Any
    _goal_rng: np.random.Generator
    _flat_obs: FlatObservation
    _vec_normalize_env: Any
    _stats_window_size: int
    verbose: int
    env: Any

    def _setup_rollouts(self) -> None:
        """The per-env training goals and the rollout statistics (called by ``_setup_model``)."""
        self._warmup_actions = np.zeros((self.n_envs, *self.action_space.shape), dtype=np.float32)
        self._new_manager_transitions = 0
        window = self._stats_window_size
        self._subgoal_reached_buffer: deque[float] = deque(maxlen=window)
        self._subgoal_remaining_buffer: deque[float] = deque(maxlen=window)
        self._relabel_rate_buffer: deque[float] = deque(maxlen=window)
        self._reset_training_goals()

    def subgoal_tolerance(self) -> float:
        """Distance under which a sub-goal counts as reached (``worker_kwargs["subgoal_tolerance"]`` or its default)."""
        tolerance = self.worker_config.subgoal_tolerance
        return self.goal_box.default_tolerance() if tolerance is None else tolerance

    def _reset_training_goals(self) -> None:
        """Training-time goals live on the algorithm, one per env; they are reset whenever ``_last_obs`` is."""
        self._goals = np.zeros((self.n_envs, self.goal_box.dim), dtype=np.float32)
        self._needs_goal = np.ones(self.n_envs, dtype=bool)
        self.manager_buffer.reset_pending(self.n_envs)

    def _setup_learn(self, total_timesteps: int, callback: MaybeCallback = None, *args: Any, **kwargs: Any):
        if self._vec_normalize_env is not None:
            raise ValueError(
                f"{type(self).__name__} does not support VecNormalize yet: sub-goals are relative changes of raw "
                "observation dims. Normalise inside the env (a gymnasium ObservationWrapper) instead."
            )
        last_obs = self._last_obs
        result = super()._setup_learn(total_timesteps, callback, *args, **kwargs)  # type: ignore[misc]
        self.manager_buffer.env = self.env  # hindsight rewards come from this env's compute_reward
        if self._last_obs is not last_obs:  # the env was reset: every env starts a fresh episode and a fresh goal
            self._reset_training_goals()
        return result

    def set_env(self, env: GymEnv, force_reset: bool = True) -> None:
        super().set_env(env, force_reset)  # type: ignore[misc]
        self.manager_buffer.env = self.env
        if force_reset:
            self._reset_training_goals()

    def current_subgoals(self) -> dict[str, np.ndarray]:
        """The training-time sub-goal of every env (for visualisation while learning).

        :return: ``relative`` (g, the change still asked for) and ``target`` (s + g on the goal dims), each
            ``(n_envs, goal_dim)``; rows of envs whose manager acts at the next step hold the last goal.
        """
        assert self._last_obs is not None, "call learn() first"
        last_obs = self._flat_obs.flatten(self._last_obs)
        return {"relative": self._goals.copy(), "target": last_obs[:, self.goal_box.dims] + self._goals}

    # ------------------------------------------------------------------ rollout hooks (SB3 calls them at every env step)
    def _sample_action(
        self, learning_starts: int, action_noise: ActionNoise | None = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        assert self._last_obs is not None, "self._last_obs was not set"
        obs = self._flat_obs.flatten(self._last_obs)
        check_finite_rows("observation", obs, self.num_timesteps)
        warmup = self.num_timesteps < learning_starts
        need = np.flatnonzero(self._needs_goal)
        if need.size > 0:
            # The manager acts at episode start and every c steps, independently in each env
            if warmup or self.num_timesteps < self.manager_config.random_subgoal_steps:
                half_range = self.goal_box.half_range
                goals = self._goal_rng.uniform(-half_range, half_range, size=(need.size, self.goal_box.dim))
            else:
                goals = self._manager_goals(obs[need], need)
            self._goals[need] = goals
            self._needs_goal[need] = False
            self.manager_buffer.start_segment(need, obs[need], self._goals[need])

        if warmup and self.goal_box.pending:
            # one random action held for a whole segment: the warm-up then shows how far the goal dims can move in c
            # steps (what goal_range="auto" measures), not how far a random walk drifts
            for i in need:
                self._warmup_actions[i] = self.policy.scale_action(self.action_space.sample())
            scaled_action = self._warmup_actions.copy()
        elif warmup:
            scaled_action = self.policy.scale_action(np.array([self.action_space.sample() for _ in range(n_envs)]))
        else:
            with th.no_grad():
                obs_t, goal_t = th.as_tensor(obs, device=self.device), th.as_tensor(self._goals, device=self.device)
                scaled_action = self.policy.worker_action(obs_t, goal_t, deterministic=False).cpu().numpy()
        if action_noise is not None:
            scaled_action = np.clip(scaled_action + action_noise(), -1, 1)
        # The buffer stores the scaled action, the env gets it in its own bounds (as SB3 does)
        return self.policy.unscale_action(scaled_action), scaled_action

    def _manager_goals(self, obs: np.ndarray, envs: np.ndarray) -> np.ndarray:
        """The manager's sampled sub-goals for ``obs`` (the observations of ``envs``), refused when not finite."""
        try:
            with th.no_grad():
                goals = self.policy.manager_goal(th.as_tensor(obs, device=self.device)).cpu().numpy()
        except ValueError:
            # torch's Normal refuses a NaN mean before we see it: name the cause where it is the manager's weights
            if all(th.isfinite(p).all() for p in self.policy.manager.parameters()):
                raise
            goals = np.full((len(envs), self.goal_box.dim), np.nan, dtype=np.float32)
        check_finite_rows("sub-goal from the manager", goals, self.num_timesteps, rows=envs)
        return goals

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
        # Bad env data stops here, before it reaches a buffer, with the env and step named
        check_finite_rows("observation", next_obs, self.num_timesteps)
        check_finite_rows("reward", np.asarray(reward, dtype=np.float64).reshape(len(dones), 1), self.num_timesteps)
        dims, goals, worker = self.goal_box.dims, self._goals, self.worker_config
        next_goals = goal_transition(obs, goals, next_obs, dims)
        worker_reward = worker.intrinsic_reward_scale * intrinsic_reward(obs, goals, next_obs, dims)
        if worker.env_reward_weight != 0.0:
            worker_reward = worker_reward + worker.env_reward_weight * reward
        # HIRO: the worker's episode is its goal, so env termination does not end its TD target (the next state's
        # value is still bootstrapped); truncations bootstrap either way
        worker_dones = np.zeros_like(dones) if worker.bootstraps_through_termination else dones
        replay_buffer.add(
            self.policy.worker_input_np(obs, goals),
            self.policy.worker_input_np(next_obs, next_goals),
            buffer_action,
            worker_reward.astype(np.float32),
            worker_dones,
            infos,
        )

        scaled_reward = self.manager_config.reward_scale * np.asarray(reward)
        lengths = self.manager_buffer.record_step(obs, buffer_action, scaled_reward, infos)
        tolerance = self.subgoal_tolerance()
        distance_left = np.linalg.norm(next_goals, axis=1)
        for i in np.flatnonzero(manager_decision_due(lengths, dones, self.manager_period)):
            truncated = bool(dones[i]) and bool(infos[i].get("TimeLimit.truncated", False))
            self._subgoal_reached_buffer.append(float(distance_left[i] <= tolerance))
            # health: the fraction of the asked-for change still missing when the segment ends (0 = reached,
            # 1 = no progress, > 1 = moved away); goals of (almost) zero size say nothing and are skipped
            asked = float(np.linalg.norm(self.manager_buffer.pending_goal(int(i))))
            if asked > tolerance:
                self._subgoal_remaining_buffer.append(float(distance_left[i]) / asked)
            self.manager_buffer.end_segment(
                int(i), next_obs[i], terminated=bool(dones[i]) and not truncated, truncated=truncated
            )
            self._needs_goal[i] = True
            self._new_manager_transitions += 1
        self._goals = next_goals.astype(np.float32)
        self._last_obs = new_obs  # type: ignore[assignment]

    def dump_logs(self) -> None:
        for key, values in (
            ("subgoal_reached", self._subgoal_reached_buffer),
            ("subgoal_remaining", self._subgoal_remaining_buffer),
            ("relabel_rate", self._relabel_rate_buffer),
        ):
            if values:
                self.logger.record(f"rollout/{key}", safe_mean(list(values)))
        super().dump_logs()  # type: ignore[misc]

    def _set_inferred_goal_range(self) -> None:
        """Measure the goal range from the warm-up segments (``goal_range="auto"`` without a spec) and apply it."""
        if self.manager_buffer.size() == 0:
            raise RuntimeError("goal_range='auto': no complete warm-up segment to infer the goal range from")
        changes = self.manager_buffer.segment_changes(self.goal_box.dims)
        self.goal_box.set_half_range(infer_goal_range(changes))
        self.logger.record("train/goal_range_mean", float(np.mean(self.goal_box.half_range)))
        if self.verbose >= 1:
            print(f"goal_range='auto': inferred {np.round(self.goal_box.half_range, 4).tolist()} from {len(changes)} segments")

    def _excluded_save_params(self) -> list[str]:
        # the training goals belong to the env run of before the save: a loaded model draws them afresh
        return [
            *super()._excluded_save_params(),  # type: ignore[misc]
            "_goals",
            "_needs_goal",
            "_subgoal_reached_buffer",
            "_subgoal_remaining_buffer",
            "_relabel_rate_buffer",
            "_warmup_actions",
        ]
