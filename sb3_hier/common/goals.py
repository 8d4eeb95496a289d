"""Goal space of the hierarchy: which observation dims a sub-goal addresses, how far, and the paper's goal equations.

Every equation of the seed paper that involves a goal lives here exactly once, so each can be pinned by a unit
test and checked against the paper (and HIRO, Nachum et al. 2018):

* goal transition      h(s_t, g_t, s_{t+1}) = s_t[dims] + g_t − s_{t+1}[dims]
* intrinsic reward     r_int(s_t, g_t, s_{t+1}) = −‖s_t[dims] + g_t − s_{t+1}[dims]‖₂
* multi-step rollout   g̃_i = g̃_0 + s_0[dims] − s_i[dims]           (h applied i times telescopes to this)
* relabel candidates   {g_t, s_{t+c} − s_t, 8 × N(s_{t+c} − s_t, (0.5·range)²)}, clipped to the goal range

The module knows nothing of robosuite: an environment exposes a :class:`GoalSpec` (plain data) through a
``goal_spec`` attribute and the algorithm reads it when ``goal_dims="auto"``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_hier.common.validation import check_box


@dataclass(frozen=True)
class GoalSpec:
    """The default sub-goal specification an environment offers to a hierarchical agent.

    :param dims: indices of the observation entries a sub-goal is a relative change of (e.g. the end-effector xyz).
    :param ranges: half-widths of the goal box, one per dim, in observation units: the manager may ask for a change
        of at most ``ranges[k]`` along ``dims[k]`` within one manager period.
    :param names: optional human-readable name of each goal dim (used in plots and logs).
    """

    dims: tuple[int, ...]
    ranges: tuple[float, ...]
    names: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        object.__setattr__(self, "dims", tuple(int(d) for d in self.dims))
        object.__setattr__(self, "ranges", tuple(float(r) for r in self.ranges))
        object.__setattr__(self, "names", tuple(str(n) for n in self.names))
        if len(self.dims) != len(self.ranges):
            raise ValueError(f"GoalSpec: {len(self.dims)} dims but {len(self.ranges)} ranges; give one range per dim")
        if self.names and len(self.names) != len(self.dims):
            raise ValueError(f"GoalSpec: {len(self.dims)} dims but {len(self.names)} names")


def find_goal_spec(env: Any) -> GoalSpec | None:
    """Return the :class:`GoalSpec` an environment (gymnasium env, wrapper chain or SB3 VecEnv) exposes, if any.

    :param env: the environment to inspect; a ``VecEnv`` is asked for the attribute of its first sub-env.
    :return: the spec, or ``None`` when the environment offers none.
    """
    if env is None:
        return None
    spec: Any = None
    if hasattr(env, "get_attr") and hasattr(env, "num_envs"):  # SB3 VecEnv
        # Ask first: a SubprocVecEnv's worker process dies on get_attr of a missing attribute
        if hasattr(env, "has_attr") and not env.has_attr("goal_spec"):
            return None
        try:
            spec = env.get_attr("goal_spec", indices=[0])[0]
        except AttributeError:
            spec = None
    else:
        unwrapped = getattr(env, "unwrapped", env)
        spec = getattr(unwrapped, "goal_spec", None)
        if spec is None:
            spec = getattr(env, "goal_spec", None)
    if spec is None:
        return None
    if isinstance(spec, GoalSpec):
        return spec
    if isinstance(spec, dict):
        return GoalSpec(**spec)
    raise TypeError(f"env.goal_spec must be a GoalSpec or a dict with 'dims' and 'ranges', got {type(spec).__name__}")


def resolve_goal_config(
    observation_space: spaces.Space,
    goal_dims: str | Sequence[int] | np.ndarray,
    goal_range: str | float | Sequence[float] | np.ndarray,
    env: Any = None,
    infer_missing_range: bool = False,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Validate the user's goal configuration (or read the env's :class:`GoalSpec`) and return it as arrays.

    Every error names the argument, the offending value and what is allowed, and is raised at construction time.

    :param observation_space: the (flat) observation space, a 1-D ``Box``: for a Dict env its
        :class:`~sb3_hier.common.spaces.FlatObservation` view.
    :param goal_dims: ``"auto"`` (read ``env.goal_spec``) or a non-empty sequence of distinct observation indices.
    :param goal_range: ``"auto"`` (from the spec), one positive float for every dim, or one positive float per dim.
    :param env: the environment, consulted only for ``"auto"``.
    :param infer_missing_range: with ``goal_range="auto"`` and no spec for these dims, return ``None`` as the ranges
        (the caller infers them from data, see :func:`infer_goal_range`) instead of raising.
    :return: ``(dims, ranges)`` as int64 and float32 arrays of equal length (ranges ``None``: to be inferred).
    """
    check_box(
        "observation_space",
        observation_space,
        hint=". For a Dict observation space pass its flat view, sb3_hier.common.spaces.FlatObservation(space).space "
        "(translate Dict goal_dims with FlatObservation.resolve_goal_dims first), as the algorithms do.",
    )
    assert isinstance(observation_space, spaces.Box)
    obs_dim = int(observation_space.shape[0])
    spec: GoalSpec | None = None
    if isinstance(goal_dims, str) or isinstance(goal_range, str):
        spec = find_goal_spec(env)
    if isinstance(goal_dims, str):
        if goal_dims != "auto":
            raise ValueError(f"goal_dims={goal_dims!r}: expected 'auto' or a sequence of observation indices")
        if spec is None:
            raise ValueError(
                "goal_dims='auto' but the environment exposes no `goal_spec`; pass goal_dims=[...] (indices into the "
                f"observation vector of length {obs_dim}) and goal_range=... explicitly"
            )
        dims_arr = np.asarray(spec.dims)
    else:
        dims_arr = np.asarray(goal_dims)
    if dims_arr.ndim != 1 or dims_arr.size == 0:
        raise ValueError(f"goal_dims={goal_dims!r}: must be a non-empty 1-D sequence of observation indices")
    if not np.issubdtype(dims_arr.dtype, np.integer):
        raise TypeError(f"goal_dims={goal_dims!r}: indices must be integers, got dtype {dims_arr.dtype}")
    if dims_arr.min() < 0 or dims_arr.max() >= obs_dim:
        raise ValueError(
            f"goal_dims={dims_arr.tolist()}: every index must lie in [0, {obs_dim - 1}] (observation size {obs_dim})"
        )
    if len(np.unique(dims_arr)) != len(dims_arr):
        raise ValueError(f"goal_dims={dims_arr.tolist()}: indices must be distinct")

    if isinstance(goal_range, str):
        if goal_range != "auto":
            raise ValueError(
                f"goal_range={goal_range!r}: expected 'auto', a positive float or one positive float per goal dim"
            )
        spec_fits = spec is not None and tuple(dims_arr.tolist()) == spec.dims
        if not spec_fits and infer_missing_range:
            return dims_arr.astype(np.int64), None
        if spec is None:
            raise ValueError("goal_range='auto' but the environment exposes no `goal_spec`; pass goal_range=... explicitly")
        if not isinstance(goal_dims, str) and tuple(dims_arr.tolist()) != spec.dims:
            raise ValueError(
                f"goal_range='auto' takes the ranges of the env's goal_spec (dims {list(spec.dims)}), but goal_dims="
                f"{dims_arr.tolist()} differs; pass goal_range explicitly"
            )
        range_arr = np.asarray(spec.ranges, dtype=np.float64)
    else:
        try:
            range_arr = np.asarray(goal_range, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise TypeError(f"goal_range={goal_range!r}: must be a float or a sequence of floats") from e
        if range_arr.ndim == 0:
            range_arr = np.full(len(dims_arr), float(range_arr))
    if range_arr.shape != dims_arr.shape:
        raise ValueError(
            f"goal_range has shape {range_arr.shape} but goal_dims has {len(dims_arr)} entries: give one half-width per "
            "goal dim, or a single float"
        )
    if not np.all(np.isfinite(range_arr)):
        raise ValueError(f"goal_range={range_arr.tolist()}: every half-width must be finite (no NaN or inf)")
    if np.any(range_arr <= 0):
        raise ValueError(f"goal_range={range_arr.tolist()}: every half-width must be > 0")
    return dims_arr.astype(np.int64), range_arr.astype(np.float32)


def infer_goal_range(changes: np.ndarray, quantile: float = 0.99, factor: float = 2.0) -> np.ndarray:
    """A goal box from how far the goal dims moved over whole manager periods: ``factor`` × the ``quantile`` of
    ``|Δ|`` per dim.

    Fed with segments of *committed* random actions (one action held for the whole period), the quantile measures
    what a worker can reach in c steps. The box is twice that by default, like HIRO's ±10 on AntMaze, which is more
    than c steps cover: with a scripted worker and uniformly random sub-goals, a box of 2× the reach solves 35–48%
    of the U-maze's episodes against 22% at 1× (and 32% vs 20% on PointMaze_UMaze; docs/benchmarks.md).

    :param changes: ``s_{t+c}[dims] − s_t[dims]`` of complete segments, ``(n_segments, goal_dim)``.
    :param quantile: which quantile of ``|Δ|`` per dim measures the reach (0.99: nearly the largest, robust to outliers).
    :param factor: half-width as a multiple of that reach.
    :return: half-widths, ``(goal_dim,)`` float32.
    :raises ValueError: a goal dim that never moved (no range can be inferred for it).
    """
    if changes.ndim != 2 or len(changes) == 0:
        raise ValueError(f"infer_goal_range needs a non-empty (n_segments, goal_dim) array, got shape {changes.shape}")
    ranges = factor * np.quantile(np.abs(changes), quantile, axis=0)
    still = np.flatnonzero(~(ranges > 0))
    if still.size:
        raise ValueError(
            f"goal_range='auto': goal dim(s) at position {still.tolist()} did not move over {len(changes)} warm-up "
            "segments, so no range can be inferred; pass goal_range=... explicitly"
        )
    return ranges.astype(np.float32)


def goal_transition(obs: np.ndarray, goal: np.ndarray, next_obs: np.ndarray, dims: np.ndarray) -> np.ndarray:
    """Relative-goal transition h(s, g, s') = s[dims] + g − s'[dims] (HIRO eq. 2): the target s + g stays fixed.

    :param obs: observations s_t, shape ``(..., obs_dim)``.
    :param goal: relative goals g_t, shape ``(..., goal_dim)``.
    :param next_obs: observations s_{t+1}, shape ``(..., obs_dim)``.
    :param dims: goal dims into the observation.
    :return: g_{t+1}, shape ``(..., goal_dim)``.
    """
    return obs[..., dims] + goal - next_obs[..., dims]


def intrinsic_reward(obs: np.ndarray, goal: np.ndarray, next_obs: np.ndarray, dims: np.ndarray) -> np.ndarray:
    """Worker reward r_int = −‖s[dims] + g − s'[dims]‖₂ (HIRO eq. 3): the distance still left to the sub-goal.

    :param obs: observations s_t, shape ``(..., obs_dim)``.
    :param goal: relative goals g_t, shape ``(..., goal_dim)``.
    :param next_obs: observations s_{t+1}, shape ``(..., obs_dim)``.
    :param dims: goal dims into the observation.
    :return: rewards, shape ``(...)``.
    """
    return -np.linalg.norm(goal_transition(obs, goal, next_obs, dims), axis=-1)


def rollout_goals(goals: th.Tensor, goal_obs_seq: th.Tensor) -> th.Tensor:
    """Roll candidate goals forward along a recorded segment: g̃_i = g̃_0 + s_0[dims] − s_i[dims].

    This is :func:`goal_transition` applied i times (the intermediate states cancel), computed for all candidates and
    all steps at once.

    :param goals: candidate goals at the segment start, shape ``(batch, n_candidates, goal_dim)``.
    :param goal_obs_seq: the goal dims of the recorded states s_0 … s_{c−1}, shape ``(batch, c, goal_dim)``.
    :return: goals seen by the worker at each step, shape ``(batch, n_candidates, c, goal_dim)``.
    """
    offset = goal_obs_seq[:, :1, :] - goal_obs_seq  # s_0 − s_i, shape (batch, c, goal_dim)
    return goals.unsqueeze(2) + offset.unsqueeze(1)


def candidate_goals(
    stored_goal: th.Tensor,
    achieved_change: th.Tensor,
    goal_range: th.Tensor,
    n_samples: int = 8,
    std_fraction: float = 0.5,
    generator: th.Generator | None = None,
) -> th.Tensor:
    """HIRO's relabel candidates: the stored goal, the achieved change s_{t+c} − s_t, and Gaussian samples around it.

    Candidate 0 is always the stored goal and candidate 1 the achieved change, so a caller can tell "kept" from
    "relabeled" by the chosen index.

    :param stored_goal: goals the manager actually emitted, shape ``(batch, goal_dim)``.
    :param achieved_change: s_{t+c}[dims] − s_t[dims] of the recorded segment, shape ``(batch, goal_dim)``.
    :param goal_range: half-widths of the goal box, shape ``(goal_dim,)``.
    :param n_samples: number of Gaussian candidates (HIRO: 8).
    :param std_fraction: their standard deviation as a fraction of ``goal_range`` (HIRO: 0.5).
    :param generator: optional torch generator for reproducible sampling.
    :return: candidates clipped to ``[-goal_range, goal_range]``, shape ``(batch, 2 + n_samples, goal_dim)``.
    """
    batch, goal_dim = stored_goal.shape
    noise = th.randn((batch, n_samples, goal_dim), generator=generator, device=stored_goal.device, dtype=stored_goal.dtype)
    samples = achieved_change.unsqueeze(1) + noise * (std_fraction * goal_range)
    candidates = th.cat([stored_goal.unsqueeze(1), achieved_change.unsqueeze(1), samples], dim=1)
    return th.maximum(th.minimum(candidates, goal_range), -goal_range)


def default_subgoal_tolerance(goal_range: np.ndarray) -> float:
    """Distance under which a sub-goal counts as reached for ``rollout/subgoal_reached``: 10% of the range's norm.

    :param goal_range: half-widths of the goal box.
    """
    return 0.1 * math.sqrt(float(np.sum(np.square(goal_range))))


class GoalBox:
    """The manager's action space in goal units: the observation dims a sub-goal moves and how far (±``half_range``).

    The algorithm makes one from its ``goal_dims``/``goal_range`` and hands the same object to its policy, which reads
    it: there is one owner of the goal configuration. With ``goal_range="auto"`` and no env spec the box starts
    ``pending`` (unit half-widths that steer nothing during the warm-up) until :meth:`set_half_range` applies the
    measured one.

    :param dims: observation indices (into the flat observation) a sub-goal addresses.
    :param half_range: half-widths of the box, one per dim.
    :param pending: whether ``half_range`` is still to be measured.
    """

    def __init__(self, dims: Sequence[int] | np.ndarray, half_range: Sequence[float] | np.ndarray, pending: bool = False):
        self.dims = np.asarray(dims, dtype=np.int64)
        self.half_range = np.asarray(half_range, dtype=np.float32)
        self.pending = bool(pending)
        self._tensors: dict[th.device, tuple[th.Tensor, th.Tensor]] = {}

    @property
    def dim(self) -> int:
        """Number of goal dims."""
        return len(self.dims)

    @property
    def space(self) -> spaces.Box:
        """The box as a gymnasium space (what the manager's goals are in)."""
        return spaces.Box(-self.half_range, self.half_range, dtype=np.float32)

    def set_half_range(self, half_range: np.ndarray) -> None:
        """Apply measured half-widths (``goal_range="auto"`` after the warm-up); the box is then no longer pending.

        :param half_range: positive half-widths, ``(dim,)``.
        """
        half_range = np.asarray(half_range, dtype=np.float32)
        if half_range.shape != (self.dim,) or not np.all(half_range > 0):
            raise ValueError(f"goal_range={half_range.tolist()}: need {self.dim} positive half-widths")
        self.half_range = half_range
        self.pending = False
        self._tensors = {}

    def tensors(self, device: th.device | str) -> tuple[th.Tensor, th.Tensor]:
        """``(dims, half_range)`` as tensors on ``device`` for the training path (made once per device and range)."""
        device = th.device(device)
        if device not in self._tensors:
            self._tensors[device] = (th.as_tensor(self.dims, device=device), th.as_tensor(self.half_range, device=device))
        return self._tensors[device]

    def default_tolerance(self) -> float:
        """10 % of the box's half-range norm (:func:`default_subgoal_tolerance`)."""
        return default_subgoal_tolerance(self.half_range)

    def __getstate__(self) -> dict[str, Any]:
        return {"dims": self.dims, "half_range": self.half_range, "pending": self.pending}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["dims"], state["half_range"], state["pending"])  # type: ignore[misc]

    def __repr__(self) -> str:
        return (
            f"GoalBox(dims={self.dims.tolist()}, half_range={np.round(self.half_range, 4).tolist()}, pending={self.pending})"
        )
