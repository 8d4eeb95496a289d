"""The two-level policy: one SB3 ``BasePolicy`` owning the manager and the worker as submodules.

Owning both levels in one module keeps SB3's machinery working unchanged: ``policy.pth`` in the zip holds both levels
(and their entropy coefficients), ``set_training_mode``/``.to(device)`` reach everything, ``policy.save()`` works.

Acting carries the hierarchy's memory in ``state``, the way ``RecurrentPPO`` carries LSTM states, so
``evaluate_policy`` and ``EvalCallback`` work and never touch the training-time goals held by the algorithm::

    state = HierarchyState(previous_goal_obs, goal, steps_since_decision)
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.sac.policies import SACPolicy
from torch import nn

from sb3_hier.common.clock import manager_decision_due
from sb3_hier.common.critics import LayerNormSACPolicy
from sb3_hier.common.extractors import ObservationSubset
from sb3_hier.common.goals import GoalBox, goal_transition
from sb3_hier.common.spaces import FlatObservation
from sb3_hier.common.updates import EntropyCoefficient
from sb3_hier.common.validation import check_spaces

#: the policy arguments the algorithm sets, and the algorithm's argument a user sets instead (in policy_kwargs, an error)
SET_BY_ALGORITHM = {
    "goal_box": "goal_dims=... and goal_range=...",
    "goal_dims": "goal_dims=...",
    "goal_range": "goal_range=...",
    "manager_period": "manager_period=...",
    "manager_lr_schedule": "manager_kwargs['learning_rate']",
    "manager_ent_coef": "manager_kwargs['ent_coef']",
    "manager_ent_coef_learning_rate": "manager_kwargs['ent_coef_learning_rate']",
    "manager_ent_coef_max": "manager_kwargs['ent_coef_max']",
    "manager_target_entropy": "manager_kwargs['target_entropy']",
    "worker_ent_coef": "ent_coef=...",
    "worker_target_entropy": "target_entropy=...",
    "worker_observation_dims": "worker_kwargs['observation_dims']",
}


class HierarchyState(NamedTuple):
    """What :meth:`HierarchicalPolicy.predict` returns as ``state`` and takes back, one row per env.

    A tuple, so it unpacks and indexes as the plain 3-tuple it replaces (``state[2]`` is ``steps_since_decision``);
    ``predict`` accepts a plain tuple of the same three arrays too.
    """

    #: the goal dims of the observation the last action was chosen for, ``(n_envs, goal_dim)``
    previous_goal_obs: np.ndarray
    #: the current relative sub-goal g (the change still asked for from there), ``(n_envs, goal_dim)``
    goal: np.ndarray
    #: env steps taken under the current goal, ``(n_envs,)`` (``manager_period`` or more: the manager acts next)
    steps_since_decision: np.ndarray


def worker_observation_space(observation_space: spaces.Box, goal_dim: int) -> spaces.Box:
    """The worker's input space: the env observation followed by the (unbounded) relative goal.

    The goal part is unbounded because the goal transition g' = s + g − s' can leave the manager's box.

    :param observation_space: the env's flat Box observation space.
    :param goal_dim: number of goal dims.
    """
    low = np.concatenate([observation_space.low, np.full(goal_dim, -np.inf)]).astype(np.float32)
    high = np.concatenate([observation_space.high, np.full(goal_dim, np.inf)]).astype(np.float32)
    return spaces.Box(low, high, dtype=np.float32)


class HierarchicalPolicy(BasePolicy):
    """Manager (SAC on the env observation, acting in the goal box) + worker (on observation ⊕ goal).

    Subclasses choose the worker: :class:`sb3_hier.hsac.policies.HierarchicalSACPolicy` (tanh-Gaussian SAC) or
    :class:`sb3_hier.hddpg.policies.HierarchicalDDPGPolicy` (deterministic). The same class serves as ``"MlpPolicy"``
    (Box observations) and ``"MultiInputPolicy"`` (a Dict of Box entries): both levels see the flat vector of
    :class:`~sb3_hier.common.spaces.FlatObservation`, and :meth:`predict` flattens dict observations itself.

    :param observation_space: the env's observation space: a 1-D Box, or a Dict of 1-D Box entries.
    :param action_space: the env's Box action space (the worker's).
    :param lr_schedule: the worker's learning-rate schedule.
    :param goal_box: the goal box (dims and half-widths) the manager acts in, owned with the algorithm
        (:class:`~sb3_hier.common.goals.GoalBox`); the policy reads it and never copies it.
    :param manager_period: steps between manager decisions (the paper's c).
    :param manager_lr_schedule: the manager's learning-rate schedule (default: the worker's).
    :param net_arch: hidden layers of both levels (SB3 format); default [256, 256] (seed paper).
    :param activation_fn: activation of both levels.
    :param layer_norm: LayerNorm in both levels' critics (:class:`~sb3_hier.common.critics.LayerNormSACPolicy`; a
        worker without one, HierarchicalDDPG's, refuses it: give ``manager_net_kwargs=dict(layer_norm=True)``).
    :param manager_net_kwargs: extra ``SACPolicy`` kwargs of the manager only (e.g. ``net_arch``), override the above.
    :param worker_net_kwargs: extra kwargs of the worker's policy class only, override the above.
    :param manager_ent_coef: the manager's entropy coefficient (float, ``"auto"`` or ``"auto_<init>"``).
    :param worker_ent_coef: the worker's entropy coefficient (ignored by deterministic workers).
    :param manager_target_entropy: target entropy of a learned manager α (default 0; ``"auto"`` = −goal_dim).
    :param worker_target_entropy: target entropy of a learned worker α (``"auto"`` = −action_dim).
    :param manager_ent_coef_learning_rate: learning rate of the manager's learned α (``None``: the manager's).
    :param manager_ent_coef_max: upper bound of the manager's learned α (``None``: unbounded).
    :param fused_optimizers: use torch's fused Adam kernel (the same update rule as SB3's default Adam, one kernel for
        all parameters); ignored where ``optimizer_kwargs`` is given in ``manager_net_kwargs``/``worker_net_kwargs``.
    :param worker_observation_dims: the (flat) observation entries the worker's networks see beside the goal
        (``None``: all); set by the algorithm from ``worker_kwargs["observation_dims"]``
        (:class:`~sb3_hier.common.extractors.ObservationSubset`).
    """

    worker_policy_class: type[BasePolicy] = LayerNormSACPolicy
    manager: SACPolicy
    worker: Any  # SACPolicy or TD3Policy, per subclass
    manager_ent_coef: EntropyCoefficient
    worker_ent_coef: EntropyCoefficient | None

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        goal_box: GoalBox | None = None,
        manager_period: int = 10,
        manager_lr_schedule: Schedule | None = None,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        layer_norm: bool = False,
        manager_net_kwargs: dict[str, Any] | None = None,
        worker_net_kwargs: dict[str, Any] | None = None,
        manager_ent_coef: float | str = "auto_0.1",
        worker_ent_coef: float | str = 0.2,
        manager_target_entropy: float | str = 0.0,
        worker_target_entropy: float | str = "auto",
        manager_ent_coef_learning_rate: float | None = None,
        manager_ent_coef_max: float | None = None,
        fused_optimizers: bool = True,
        worker_observation_dims: list[int] | None = None,
    ) -> None:
        check_spaces(observation_space, action_space, type(self).__name__)
        flat_observation = FlatObservation(observation_space)
        super().__init__(observation_space, action_space, squash_output=True)
        #: the flat view of ``observation_space`` that both levels act on (the identity for a Box)
        self.flat_observation = flat_observation
        self.goal_box = GoalBox([0], [1.0]) if goal_box is None else goal_box
        self.manager_period = int(manager_period)
        self.net_arch = [256, 256] if net_arch is None else net_arch
        self.activation_fn = activation_fn
        self.layer_norm = layer_norm
        self.manager_net_kwargs = dict(manager_net_kwargs or {})
        self.worker_net_kwargs = dict(worker_net_kwargs or {})
        self.manager_ent_coef_init = manager_ent_coef
        self.worker_ent_coef_init = worker_ent_coef
        self.manager_target_entropy = manager_target_entropy
        self.worker_target_entropy = worker_target_entropy
        self.manager_ent_coef_learning_rate = manager_ent_coef_learning_rate
        self.manager_ent_coef_max = manager_ent_coef_max
        self.fused_optimizers = fused_optimizers
        self._training_mode: bool | None = None

        # The manager acts in [-1, 1] and its actions are scaled by the goal box's half-widths, so a range measured
        # after the warm-up changes no network
        manager_action_space = spaces.Box(-1.0, 1.0, (self.goal_dim,), dtype=np.float32)
        flat_space = self.flat_observation.space
        self.worker_observation_space = worker_observation_space(flat_space, self.goal_dim)
        manager_lr_schedule = manager_lr_schedule or lr_schedule
        common: dict[str, Any] = {"net_arch": self.net_arch, "activation_fn": activation_fn}
        if layer_norm:
            if not issubclass(self.worker_policy_class, LayerNormSACPolicy):
                raise ValueError(
                    f"policy_kwargs['layer_norm']=True: the worker ({self.worker_policy_class.__name__}) has no LayerNorm "
                    "critic; give policy_kwargs=dict(manager_net_kwargs=dict(layer_norm=True)) for the manager's"
                )
            common["layer_norm"] = True
        self.manager = LayerNormSACPolicy(
            flat_space, manager_action_space, manager_lr_schedule, **self._level_kwargs(common, self.manager_net_kwargs)
        )
        self.worker_observation_dims = None if worker_observation_dims is None else [int(i) for i in worker_observation_dims]
        self.worker = self.worker_policy_class(
            self.worker_observation_space, self.action_space, lr_schedule, **self._worker_kwargs(common, flat_space.shape[0])
        )
        alpha_lr = manager_lr_schedule(1) if manager_ent_coef_learning_rate is None else manager_ent_coef_learning_rate
        self.manager_ent_coef = EntropyCoefficient(
            manager_ent_coef,
            self._target_entropy(manager_target_entropy, self.goal_dim),
            alpha_lr,
            max_value=manager_ent_coef_max,
            name="manager_ent_coef",
        )
        self.worker_ent_coef = self._make_worker_ent_coef(lr_schedule)

    @property
    def goal_dim(self) -> int:
        """Number of goal dims."""
        return self.goal_box.dim

    @property
    def goal_dims_t(self) -> th.Tensor:
        """The goal dims as a tensor on the policy's device."""
        return self.goal_box.tensors(self.device)[0]

    @property
    def goal_range_t(self) -> th.Tensor:
        """The goal box's half-widths as a tensor on the policy's device."""
        return self.goal_box.tensors(self.device)[1]

    def _level_kwargs(self, common: dict[str, Any], level_kwargs: dict[str, Any]) -> dict[str, Any]:
        """One level's policy kwargs: the shared ones, the fused Adam kernel where it applies, then the level's own."""
        kwargs = {**common, **level_kwargs}
        optimizer_class = kwargs.get("optimizer_class", th.optim.Adam)
        fusable = optimizer_class in (th.optim.Adam, th.optim.AdamW)
        if self.fused_optimizers and fusable and "optimizer_kwargs" not in level_kwargs:
            # Same update rule as SB3's default (for-loop) Adam, in one kernel per step
            kwargs["optimizer_kwargs"] = {"fused": True}
        return kwargs

    def _worker_kwargs(self, common: dict[str, Any], obs_dim: int) -> dict[str, Any]:
        """The worker's policy kwargs; with ``worker_observation_dims`` its networks see those entries and the goal."""
        kwargs = self._level_kwargs(common, self.worker_net_kwargs)
        if self.worker_observation_dims is None:
            return kwargs
        if "features_extractor_class" in self.worker_net_kwargs:
            raise ValueError(
                "policy_kwargs['worker_net_kwargs']['features_extractor_class'] and worker_kwargs['observation_dims'] "
                "both choose what the worker sees: give one of them"
            )
        goal_entries = range(obs_dim, obs_dim + self.goal_dim)  # s ⊕ g: the goal follows the observation
        kwargs["features_extractor_class"] = ObservationSubset
        kwargs["features_extractor_kwargs"] = {"indices": [*self.worker_observation_dims, *goal_entries]}
        return kwargs

    @staticmethod
    def _target_entropy(value: float | str, dim: int) -> float:
        if value == "auto":
            return -float(dim)
        return float(value)

    def _make_worker_ent_coef(self, lr_schedule: Schedule) -> EntropyCoefficient | None:
        action_dim = int(np.prod(self.action_space.shape))  # type: ignore[arg-type]
        return EntropyCoefficient(
            self.worker_ent_coef_init, self._target_entropy(self.worker_target_entropy, action_dim), lr_schedule(1)
        )

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            goal_box=self.goal_box,
            manager_period=self.manager_period,
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            layer_norm=self.layer_norm,
            manager_net_kwargs=self.manager_net_kwargs,
            worker_net_kwargs=self.worker_net_kwargs,
            manager_ent_coef=self.manager_ent_coef_init,
            worker_ent_coef=self.worker_ent_coef_init,
            manager_target_entropy=self.manager_target_entropy,
            worker_target_entropy=self.worker_target_entropy,
            manager_ent_coef_learning_rate=self.manager_ent_coef_learning_rate,
            manager_ent_coef_max=self.manager_ent_coef_max,
            fused_optimizers=self.fused_optimizers,
            worker_observation_dims=self.worker_observation_dims,
        )
        return data

    def set_training_mode(self, mode: bool) -> None:
        # SB3 switches modes twice per env step and each switch walks every submodule: skip the no-op switches
        if self._training_mode is mode:
            return
        self.manager.set_training_mode(mode)
        self.worker.set_training_mode(mode)
        self.training = mode
        self._training_mode = mode

    # ------------------------------------------------------------------ the two levels
    def manager_goal(self, obs: th.Tensor, deterministic: bool = False) -> th.Tensor:
        """Sub-goals (in goal units, inside ±goal_range) for a batch of env observations.

        :param obs: env observations, ``(batch, obs_dim)``.
        :param deterministic: use the mean of the manager's distribution.
        """
        scaled = self.manager._predict(obs, deterministic=deterministic)  # tanh-squashed, in [-1, 1]
        return scaled * self.goal_range_t

    def worker_action(self, obs: th.Tensor, goal: th.Tensor, deterministic: bool = False) -> th.Tensor:
        """Scaled worker actions in [-1, 1] for observations and their current relative goals.

        :param obs: env observations, ``(batch, obs_dim)``.
        :param goal: relative goals, ``(batch, goal_dim)``.
        :param deterministic: act deterministically.
        """
        return self.worker._predict(th.cat([obs, goal], dim=-1), deterministic=deterministic)

    @staticmethod
    def worker_input_np(obs: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """What the worker sees, as stored in its replay buffer: ``obs ⊕ goal``.

        :param obs: env observations, ``(n, obs_dim)``.
        :param goal: relative goals, ``(n, goal_dim)``.
        """
        return np.concatenate([obs, goal], axis=1)

    def worker_log_likelihood(self, worker_obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """log π_w(a | s ⊕ g) of scaled actions under the current worker (used by the off-policy correction).

        :param worker_obs: observations concatenated with goals, ``(N, obs_dim + goal_dim)``.
        :param actions: scaled actions in [-1, 1], ``(N, act_dim)``.
        :return: ``(N,)`` log-likelihoods.
        """
        raise NotImplementedError

    # ------------------------------------------------------------------ acting with explicit state
    def initial_state(self, n_envs: int) -> HierarchyState:
        """A state meaning "the manager acts at the next step" for ``n_envs`` envs."""
        return HierarchyState(
            np.zeros((n_envs, self.goal_dim), dtype=np.float32),
            np.zeros((n_envs, self.goal_dim), dtype=np.float32),
            np.full(n_envs, self.manager_period, dtype=np.int64),
        )

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        # Without a state every call is an episode start: the manager picks a fresh goal for each observation.
        if isinstance(observation, dict):  # a Dict space's tensors, as obs_to_tensor makes them: concatenate in key order
            n = next(iter(observation.values())).shape[0]
            observation = th.cat([observation[key].reshape(n, -1).float() for key in self.flat_observation.keys], dim=-1)
        assert isinstance(observation, th.Tensor)
        goal = self.manager_goal(observation, deterministic)
        return self.worker_action(observation, goal, deterministic)

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: HierarchyState | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
        manager_deterministic: bool | None = None,
    ) -> tuple[np.ndarray, HierarchyState]:
        """Actions for observations, carrying the current goals and manager clocks in ``state``.

        The manager acts where ``episode_start`` is true, where ``state`` is ``None``, or every ``manager_period``
        steps; in between the goal follows g' = s + g − s'.

        :param observation: env observation(s), ``(obs_dim,)`` or ``(n_envs, obs_dim)``; for a Dict space a dict of
            such arrays (one observation, or a VecEnv's batch).
        :param state: the state returned by the previous call (``None`` at the start).
        :param episode_start: per env, whether a new episode starts with this observation.
        :param deterministic: act deterministically (the worker, and the manager unless ``manager_deterministic``
            says otherwise).
        :param manager_deterministic: whether the manager's sub-goals are deterministic; ``None``: as
            ``deterministic``. ``deterministic=True, manager_deterministic=False`` samples sub-goals for a
            deterministic worker.
        :return: the actions (in the env's action bounds) and the new state.
        """
        self.set_training_mode(False)
        if isinstance(observation, tuple) and len(observation) == 2 and isinstance(observation[1], dict):
            raise ValueError("predict() got an (obs, info) tuple: pass only the observation, e.g. `obs, info = env.reset()`")
        if self.flat_observation.is_dict:
            flat = self.flat_observation.flatten(observation)
            vectorized = flat.ndim == 2
            obs_tensor = th.as_tensor(flat.reshape(-1, self.flat_observation.dim), device=self.device)
        else:
            obs_tensor, vectorized = self.obs_to_tensor(observation)  # type: ignore[assignment]
        assert isinstance(obs_tensor, th.Tensor)
        n_envs = obs_tensor.shape[0]
        obs_np = obs_tensor.cpu().numpy()
        prev_goal_obs, goal, steps = self.initial_state(n_envs) if state is None else (np.copy(s) for s in state)
        if goal.shape != (n_envs, self.goal_dim):
            raise ValueError(f"state holds goals of shape {goal.shape}, expected ({n_envs}, {self.goal_dim})")
        episode_over = np.zeros(n_envs, dtype=bool) if episode_start is None else np.asarray(episode_start, dtype=bool)
        # between manager decisions: g_{t+1} = s_t + g_t − s_{t+1} (on the goal dims)
        current = obs_np[:, self.goal_box.dims]
        goal = goal_transition(prev_goal_obs, goal, current, np.arange(self.goal_dim))
        # the same clock as in training: episode start or every manager_period steps
        new_goal = manager_decision_due(steps, episode_over.reshape(n_envs), self.manager_period)
        with th.no_grad():
            if new_goal.any():
                manager_det = deterministic if manager_deterministic is None else manager_deterministic
                goal[new_goal] = self.manager_goal(obs_tensor[th.as_tensor(new_goal)], manager_det).cpu().numpy()
                steps[new_goal] = 0
            scaled = self.worker_action(obs_tensor, th.as_tensor(goal, device=self.device), deterministic)
        actions = self.unscale_action(scaled.cpu().numpy().reshape((-1, *self.action_space.shape)))  # type: ignore[misc]
        new_state = HierarchyState(current.astype(np.float32), goal.astype(np.float32), steps + 1)
        if not vectorized:
            actions = actions.squeeze(axis=0)
        return actions, new_state

    @staticmethod
    def subgoal_from_state(state: HierarchyState) -> dict[str, np.ndarray]:
        """The sub-goal a ``predict`` state holds, for visualisation.

        :param state: a state returned by :meth:`predict`.
        :return: ``relative`` (g: the change still asked for) and ``target`` (s + g: where the manager wants the goal
            dims to be), each ``(n_envs, goal_dim)``.
        """
        prev_goal_obs, goal, _ = state
        return {"relative": goal.copy(), "target": prev_goal_obs + goal}
