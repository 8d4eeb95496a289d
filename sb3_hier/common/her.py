"""Hindsight on the env's goal for the manager: HER (Andrychowicz et al. 2017) on manager transitions of a GoalEnv.

A gymnasium-robotics ``GoalEnv`` (PointMaze, AntMaze, Fetch) returns Dict observations with ``observation``,
``achieved_goal`` and ``desired_goal`` and pays r_i = ``compute_reward(achieved_goal(s_{i+1}), desired_goal, info_i)``.
With a sparse reward almost no manager transition is paid anything; HER replaces the desired goal of a share of the
sampled transitions by a goal the same episode did achieve and pays them what the env would have paid for it. On a
manager transition (s_t, g_t, R, s_{t+L}) of L env steps (a stored segment or a sliding window):

* a new env goal G' = achieved_goal(s_τ), with τ drawn per ``goal_selection_strategy``: ``"future"`` uniformly in
  (t, T], ``"final"`` τ = T, ``"episode"`` uniformly in (0, T], where t is the transition's first env step and T the
  episode's latest stored step (its last one once the episode has ended). These are SB3 ``HerReplayBuffer``'s
  strategies at the env-step level: a goal reached inside the transition's own window counts, as SB3's ``future``
  counts the transition's own next state;
* the ``desired_goal`` entries of s_t and s_{t+L} become G' (the flat layout of :class:`~.spaces.FlatObservation`);
* R' = ``reward_scale`` × Σ_{i<L} ``compute_reward(achieved_goal(s_{t+i+1}), G', info_{t+i})``, the env's own
  function, vectorised in its first sub-env (SB3 does the same), with the step infos when ``copy_info_dict`` is on and
  ``{}`` otherwise (SB3's default);
* the done flag, the sub-goal g_t and the recorded segment (what the worker acted on) are kept, as SB3 keeps the
  done flag. The sub-goal relabeling (HIRO or HAC) then runs on the relabeled transition as on any other.

The first ``int(n_sampled_goal / (n_sampled_goal + 1) × batch)`` rows of every manager minibatch are relabeled (SB3's
``her_ratio``), except rows whose episode is unknown (rows of a buffer pickled before this existed) and, for
``"episode"``, rows of an episode the ring has begun to overwrite (SB3 drops those episodes too).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_hier.common.buffers import ManagerArrays, ManagerSegmentBuffer
from sb3_hier.common.spaces import FlatObservation

__all__ = [
    "GOAL_ENV_KEYS",
    "GOAL_SELECTION_STRATEGIES",
    "GoalEnvLayout",
    "HerOptions",
    "check_her_kwargs",
    "detect_goal_env",
    "relabel_env_goals",
    "resolve_her_options",
]

#: the Dict entries of a gymnasium GoalEnv observation
GOAL_ENV_KEYS = ("observation", "achieved_goal", "desired_goal")
#: ``her_kwargs["goal_selection_strategy"]`` values, SB3's names
GOAL_SELECTION_STRATEGIES = ("future", "final", "episode")
#: the name of the option in messages
HER_KWARGS = "manager_kwargs['her_kwargs']"


@dataclass(frozen=True)
class HerOptions:
    """The manager's HER options, SB3 ``HerReplayBuffer``'s names and defaults.

    :param n_sampled_goal: virtual transitions per real one: a share n / (n + 1) of each batch is relabeled.
    :param goal_selection_strategy: ``"future"``, ``"final"`` or ``"episode"``.
    :param copy_info_dict: keep every step's info dict and pass it to ``compute_reward`` (else ``{}``, as SB3's
        default; PointMaze's and Fetch's ``compute_reward`` do not read it).
    """

    n_sampled_goal: int = 4
    goal_selection_strategy: str = "future"
    copy_info_dict: bool = False

    @property
    def her_ratio(self) -> float:
        """The share of relabeled rows, 1 − 1 / (n_sampled_goal + 1) (SB3's ``her_ratio``)."""
        return 1.0 - 1.0 / (self.n_sampled_goal + 1)

    def as_kwargs(self) -> dict[str, Any]:
        """The options as the plain dict ``manager_kwargs["her_kwargs"]`` takes."""
        return {
            "n_sampled_goal": self.n_sampled_goal,
            "goal_selection_strategy": self.goal_selection_strategy,
            "copy_info_dict": self.copy_info_dict,
        }


def check_her_kwargs(value: Any) -> str | dict[str, Any] | None:
    """Check ``manager_kwargs["her_kwargs"]`` (without the env) and return it normalised.

    :param value: ``"auto"`` (on for GoalEnvs), ``None`` or ``False`` (off), or a dict of SB3 ``HerReplayBuffer``'s
        options (``n_sampled_goal``, ``goal_selection_strategy``, ``copy_info_dict``; missing ones take SB3's defaults;
        it turns HER on and needs a GoalEnv).
    :return: ``"auto"``, ``None``, or a dict with all three options (the strategy as a lower-case string).
    :raises TypeError: a value of another kind.
    :raises ValueError: an unknown option or a bad value, naming it and what is allowed.
    """
    if value is None or value is False:
        return None
    if isinstance(value, str):
        if value != "auto":
            raise ValueError(
                f"{HER_KWARGS}={value!r}: must be 'auto' (on for GoalEnvs), None or False (off), or a dict of "
                f"{sorted(HerOptions.__dataclass_fields__)}"
            )
        return value
    if not isinstance(value, dict):
        raise TypeError(
            f"{HER_KWARGS}={value!r}: must be 'auto', None, False or a dict such as "
            "dict(n_sampled_goal=4, goal_selection_strategy='future')"
        )
    allowed = sorted(HerOptions.__dataclass_fields__)
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        raise ValueError(f"{HER_KWARGS}: unknown option(s) {unknown}; allowed: {allowed}")
    out = HerOptions().as_kwargs() | value
    n = out["n_sampled_goal"]
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(
            f"{HER_KWARGS}['n_sampled_goal']={n!r}: must be an integer >= 1 (relabeled rows per real one; "
            f"her_kwargs=None turns HER off)"
        )
    strategy = out["goal_selection_strategy"]
    # SB3's GoalSelectionStrategy enum is taken by its name, as HerReplayBuffer takes both
    name = getattr(strategy, "name", strategy)
    if not isinstance(name, str) or name.lower() not in GOAL_SELECTION_STRATEGIES:
        raise ValueError(
            f"{HER_KWARGS}['goal_selection_strategy']={strategy!r}: must be one of {list(GOAL_SELECTION_STRATEGIES)}"
        )
    copy_infos = out["copy_info_dict"]
    if not isinstance(copy_infos, (bool, np.bool_)):
        raise TypeError(f"{HER_KWARGS}['copy_info_dict']={copy_infos!r}: must be True or False")
    return {"n_sampled_goal": int(n), "goal_selection_strategy": name.lower(), "copy_info_dict": bool(copy_infos)}


@dataclass(frozen=True)
class GoalEnvLayout:
    """Where a GoalEnv's ``achieved_goal`` and ``desired_goal`` sit in the flat observation.

    :param achieved: flat indices of ``achieved_goal``.
    :param desired: flat indices of ``desired_goal`` (as many).
    """

    achieved: np.ndarray
    desired: np.ndarray

    @classmethod
    def from_flat(cls, flat: FlatObservation) -> GoalEnvLayout | None:
        """The layout of a Dict space with the three GoalEnv entries, goals of equal size; ``None`` for any other."""
        if not flat.is_dict or not set(GOAL_ENV_KEYS) <= set(flat.keys):
            return None
        achieved, desired = flat.key_indices("achieved_goal"), flat.key_indices("desired_goal")
        if len(achieved) != len(desired):
            return None
        return cls(achieved, desired)


def _has_compute_reward(env: Any) -> bool:
    """Whether the (vectorised) env offers ``compute_reward``: asked through the VecEnv, in its sub-envs."""
    if env is None:
        return False
    if hasattr(env, "has_attr") and hasattr(env, "num_envs"):  # SB3 VecEnv (through gymnasium wrappers)
        if not env.has_attr("compute_reward"):
            return False
        if hasattr(env, "envs"):  # in-process envs: check it is a method (a subprocess cannot send one cheaply)
            return callable(env.get_attr("compute_reward", indices=[0])[0])
        return True
    unwrapped = getattr(env, "unwrapped", env)
    return callable(getattr(unwrapped, "compute_reward", None))


def detect_goal_env(observation_space: spaces.Space, env: Any) -> bool:
    """Whether ``env`` is a GoalEnv: a Dict observation space with ``observation``, ``achieved_goal`` and
    ``desired_goal`` (goals of equal size) and a callable ``compute_reward`` reachable through the VecEnv.

    :param observation_space: the env's observation space.
    :param env: the env (an SB3 VecEnv or a gymnasium env).
    """
    if not isinstance(observation_space, spaces.Dict):
        return False
    return GoalEnvLayout.from_flat(FlatObservation(observation_space)) is not None and _has_compute_reward(env)


def resolve_her_options(her_kwargs: str | dict[str, Any] | None, goal_env: bool) -> HerOptions | None:
    """The manager's HER options for this env: ``"auto"`` is on (SB3's defaults) for a GoalEnv and off otherwise.

    :param her_kwargs: the checked ``manager_kwargs["her_kwargs"]`` (:func:`check_her_kwargs`).
    :param goal_env: whether the env is a GoalEnv (:func:`detect_goal_env`).
    :raises ValueError: options given for an env that is not a GoalEnv.
    """
    if her_kwargs is None or (her_kwargs == "auto" and not goal_env):
        return None
    if her_kwargs == "auto":
        return HerOptions()
    assert isinstance(her_kwargs, dict)
    if not goal_env:
        raise ValueError(
            f"{HER_KWARGS}={her_kwargs!r}: hindsight on the env goal needs a GoalEnv, a Dict observation space with "
            f"{list(GOAL_ENV_KEYS)} (goals of equal size) and the env's compute_reward(achieved_goal, desired_goal, "
            "info); this env is not one. Leave it at 'auto' or set None"
        )
    return HerOptions(**her_kwargs)


def _goal_steps(
    buffer: ManagerSegmentBuffer, rows: np.ndarray, offsets: np.ndarray, strategy: str
) -> tuple[np.ndarray, np.ndarray]:
    """The row to search from and the episode step τ of each relabeled transition's new goal (see the module)."""
    start = buffer.episode_steps[rows] + offsets  # t: the transition's first step
    last = buffer.episode_last_step(rows)  # T
    if strategy == "final":
        return rows, last
    if strategy == "future":
        return rows, start + 1 + np.random.randint(0, last - start)  # uniform in (t, T]
    return buffer.episode_first_rows[rows], 1 + np.random.randint(0, last)  # "episode": uniform in (0, T]


def relabel_env_goals(
    arrays: ManagerArrays,
    buffer: ManagerSegmentBuffer,
    rows: np.ndarray,
    offsets: np.ndarray,
    options: HerOptions,
    layout: GoalEnvLayout,
    reward_scale: float,
) -> tuple[ManagerArrays, int]:
    """Relabel the env goal of the first ``int(her_ratio × n)`` transitions of a manager batch (see the module).

    :param arrays: the batch, read from ``buffer`` at (``rows``, ``offsets``) (:meth:`~.ManagerSegmentBuffer.get_arrays`
        or :meth:`~.ManagerSegmentBuffer.get_window_arrays`); not modified.
    :param buffer: the manager buffer (with its env set, for ``compute_reward``).
    :param rows: the batch's rows, ``(n,)``.
    :param offsets: the batch's window offsets (zeros for stored segments), ``(n,)``.
    :param options: the HER options.
    :param layout: the flat indices of ``achieved_goal`` and ``desired_goal``.
    :param reward_scale: ``manager_kwargs["reward_scale"]``.
    :return: the batch with the relabeled rows' observations, next observations and rewards replaced, and how many
        rows were relabeled. Draws from numpy's global generator (as SB3's buffers), only for ``"future"`` and
        ``"episode"``.
    """
    rows, offsets = np.asarray(rows, dtype=np.int64), np.asarray(offsets, dtype=np.int64)
    candidates = np.arange(int(options.her_ratio * len(rows)))
    eligible = buffer.episode_known(rows[candidates])
    if options.goal_selection_strategy == "episode":
        eligible &= buffer.episode_start_intact(rows[candidates])
    chosen = candidates[eligible]
    if chosen.size == 0:
        return arrays, 0
    r, j = rows[chosen], offsets[chosen]
    search_rows, steps = _goal_steps(buffer, r, j, options.goal_selection_strategy)
    goals = buffer.episode_states(search_rows, steps)[:, layout.achieved]

    observations, next_observations = arrays.observations.copy(), arrays.next_observations.copy()
    observations[np.ix_(chosen, layout.desired)] = goals
    next_observations[np.ix_(chosen, layout.desired)] = goals

    # achieved_goal after each step i of the window: s_{t+i+1}, the next recorded state or, for the last step, the
    # transition's next observation
    mask = arrays.segment_mask[chosen] > 0
    lengths = mask.sum(axis=1)
    states = arrays.segment_observations[chosen]
    after = np.concatenate([states[:, 1:], np.zeros_like(states[:, :1])], axis=1)
    after[np.arange(len(chosen)), lengths - 1] = arrays.next_observations[chosen]
    achieved = after[..., layout.achieved][mask]  # the window steps of every row, row after row
    desired = np.repeat(goals, lengths, axis=0)
    if options.copy_info_dict:
        infos: Any = copy.deepcopy(list(buffer.window_infos(r, j)[mask]))  # compute_reward may write into them
    else:
        infos = [{} for _ in range(len(achieved))]
    per_step = np.zeros(mask.shape, dtype=np.float64)
    per_step[mask] = buffer.compute_reward(achieved, desired, infos)
    rewards = arrays.rewards.copy()
    rewards[chosen] = (reward_scale * per_step.sum(axis=1)).astype(rewards.dtype)
    relabeled = arrays._replace(observations=observations, next_observations=next_observations, rewards=rewards)
    return relabeled, int(chosen.size)
