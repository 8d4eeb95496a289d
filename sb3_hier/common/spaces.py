"""The flat view of an observation space that the hierarchy's networks, goals and buffers work on.

Sub-goals are relative changes of observation *entries*, so both levels and both replay buffers need one flat vector.
:class:`FlatObservation` gives it for the two spaces a hierarchical agent accepts:

* a 1-D ``Box``: the identity (the space itself, observations cast to float32);
* a ``Dict`` of 1-D ``Box`` entries (gymnasium-robotics' ``GoalEnv``\\ s: ``achieved_goal``, ``desired_goal``,
  ``observation``): the entries concatenated in the Dict space's own key order (gymnasium sorts the keys of a plain
  dict, so PointMaze gives ``achieved_goal`` 0–1, ``desired_goal`` 2–3, ``observation`` 4–7). This is the layout of
  ``gymnasium.spaces.flatten``; ``goal_dims`` given as indices index this vector.

The algorithm keeps the env's own space as ``model.observation_space`` (SB3 compares it on ``load``/``set_env``) and
gives the flat one to the networks and buffers; ``predict`` and the rollout flatten every observation they get.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_hier.common.validation import check_observation_space

__all__ = ["FlatObservation"]

#: the Dict entry ``goal_dims="auto"`` picks on a Dict space without a ``goal_spec`` (gymnasium's GoalEnv convention)
ACHIEVED_GOAL_KEY = "achieved_goal"


class FlatObservation:
    """Flattens observations of a 1-D ``Box`` or a ``Dict`` of 1-D ``Box`` entries into one float32 vector.

    :param observation_space: the env's observation space.
    :raises TypeError: for any other space (naming the offending Dict entry), e.g. a nested Dict, a ``Discrete``
        entry or an image (:func:`~sb3_hier.common.validation.check_observation_space`).
    """

    def __init__(self, observation_space: spaces.Space) -> None:
        check_observation_space(observation_space)
        self.observation_space = observation_space
        #: key -> (start, stop) of its entries in the flat vector; empty for a Box space
        self.layout: dict[Any, tuple[int, int]] = {}
        if isinstance(observation_space, spaces.Box):
            self.space: spaces.Box = observation_space
            return
        assert isinstance(observation_space, spaces.Dict)
        lows, highs, start = [], [], 0
        for key, sub in observation_space.spaces.items():
            assert isinstance(sub, spaces.Box)
            size = int(sub.shape[0])
            self.layout[key] = (start, start + size)
            start += size
            lows.append(sub.low)
            highs.append(sub.high)
        with np.errstate(over="ignore"):  # float64 bounds beyond float32's range become ±inf, as intended
            low = np.concatenate(lows).astype(np.float32)
            high = np.concatenate(highs).astype(np.float32)
        self.space = spaces.Box(low, high, dtype=np.float32)

    @property
    def is_dict(self) -> bool:
        """Whether the env's space is a Dict (else a Box, returned unchanged)."""
        return bool(self.layout)

    @property
    def keys(self) -> list[Any]:
        """The Dict keys in flat order (empty for a Box space)."""
        return list(self.layout)

    @property
    def dim(self) -> int:
        """Size of the flat vector."""
        return int(self.space.shape[0])

    def key_indices(self, key: Any) -> np.ndarray:
        """Flat indices of one Dict entry.

        :param key: a key of the Dict space.
        :return: int64 indices into the flat vector.
        """
        if key not in self.layout:
            raise KeyError(f"key={key!r}: not an entry of the observation space; its keys are {self.keys}")
        start, stop = self.layout[key]
        return np.arange(start, stop, dtype=np.int64)

    def describe(self) -> str:
        """The layout in words, e.g. ``"achieved_goal: 0-1, desired_goal: 2-3, observation: 4-7"``, for messages."""
        if not self.is_dict:
            return f"Box: 0-{self.dim - 1}"
        return ", ".join(f"{key}: {start}-{stop - 1}" for key, (start, stop) in self.layout.items())

    def flatten(self, observation: Any) -> np.ndarray:
        """One observation ``(dim,)`` or a batch ``(n, dim)`` (VecEnv observations) as a new float32 array.

        :param observation: for a Box space an array ``(obs_dim,)`` or ``(n, obs_dim)``; for a Dict space a mapping
            with every key, each value ``(size,)`` (one observation) or ``(n, size)`` (a batch).
        :return: always a fresh array (callers may write into it).
        """
        if not self.is_dict:
            return np.array(observation, dtype=np.float32)
        if not isinstance(observation, Mapping):
            raise TypeError(
                f"observation of type {type(observation).__name__}: this observation space is a Dict, pass a dict with "
                f"the keys {self.keys}"
            )
        missing = [key for key in self.layout if key not in observation]
        if missing:
            raise ValueError(f"observation lacks the keys {missing} of the Dict observation space (keys {self.keys})")
        parts: list[np.ndarray] = []
        batch: int | None = None  # -1: a single observation
        for key, (start, stop) in self.layout.items():
            part = np.asarray(observation[key], dtype=np.float32)
            size = stop - start
            if part.shape == (size,):
                n = -1
            elif part.ndim == 2 and part.shape[1] == size:
                n = int(part.shape[0])
            else:
                raise ValueError(
                    f"observation[{key!r}] has shape {part.shape}: expected ({size},) or (n_envs, {size}) for this "
                    "Dict observation space"
                )
            if batch is not None and n != batch:
                raise ValueError(
                    "the entries of a Dict observation disagree on the batch size: "
                    + ", ".join(f"{k!r} {np.shape(observation[k])}" for k in self.layout)
                )
            batch = n
            parts.append(part)
        return np.concatenate(parts, axis=-1)

    def resolve_goal_dims(self, goal_dims: Any, has_goal_spec: bool) -> Any:
        """Translate Dict-specific ``goal_dims`` into flat indices.

        The Dict-only forms are ``"auto"`` (the ``achieved_goal`` entry, unless the env has a ``goal_spec``), a key name
        (all of that entry) and a mapping from key names to indices *within* each entry, e.g.
        ``{"observation": [0, 1, 2]}`` for FetchPush's gripper position (entries in the Dict's key order, each key's
        indices in the order given). Anything else is returned unchanged for
        :func:`~sb3_hier.common.goals.resolve_goal_config`, which validates it against :attr:`space`: integer indices
        into the flat vector, or ``"auto"`` when the env has a ``goal_spec`` (whose dims then index the flat vector too).

        :param goal_dims: the user's ``goal_dims``.
        :param has_goal_spec: whether the env exposes a ``goal_spec`` (it takes precedence for ``"auto"``).
        """
        if isinstance(goal_dims, Mapping):
            return self._resolve_goal_dims_mapping(goal_dims)
        if not self.is_dict or not isinstance(goal_dims, str):
            return goal_dims
        if goal_dims == "auto":
            if has_goal_spec:
                return goal_dims
            if ACHIEVED_GOAL_KEY not in self.layout:
                raise ValueError(
                    f"goal_dims='auto' on a Dict observation space reads its {ACHIEVED_GOAL_KEY!r} entry (or the env's "
                    f"goal_spec), but this one has neither; pass goal_dims=<key name> or indices into the flat "
                    f"observation ({self.describe()})"
                )
            return self.key_indices(ACHIEVED_GOAL_KEY)
        if goal_dims in self.layout:
            return self.key_indices(goal_dims)
        raise ValueError(
            f"goal_dims={goal_dims!r}: expected 'auto', a key of the Dict observation space ({self.keys}), a mapping "
            f"{{key: [indices within that entry]}} or indices into the flat observation ({self.describe()})"
        )

    def _resolve_goal_dims_mapping(self, goal_dims: Mapping[Any, Any]) -> np.ndarray:
        if not self.is_dict:
            raise ValueError(
                f"goal_dims={dict(goal_dims)!r}: a mapping of Dict keys to indices needs a Dict observation space; this "
                f"one is a Box of size {self.dim}, pass indices into it"
            )
        if not goal_dims:
            raise ValueError(f"goal_dims={{}}: name at least one key of the Dict observation space ({self.keys})")
        flat_dims: list[np.ndarray] = []
        for key in self.layout:  # the flat vector's order, whatever order the mapping was written in
            if key not in goal_dims:
                continue
            start, stop = self.layout[key]
            within = np.asarray(goal_dims[key])
            if within.ndim != 1 or within.size == 0 or not np.issubdtype(within.dtype, np.integer):
                raise ValueError(
                    f"goal_dims[{key!r}]={goal_dims[key]!r}: expected a non-empty list of integer indices within the "
                    f"{key!r} entry (size {stop - start})"
                )
            if within.min() < 0 or within.max() >= stop - start:
                raise ValueError(
                    f"goal_dims[{key!r}]={within.tolist()}: indices within the {key!r} entry must lie in "
                    f"[0, {stop - start - 1}]"
                )
            flat_dims.append(start + within.astype(np.int64))
        unknown = [key for key in goal_dims if key not in self.layout]
        if unknown:
            raise ValueError(f"goal_dims names {unknown}: not keys of the Dict observation space ({self.describe()})")
        return np.concatenate(flat_dims)
