"""The worker's view of its input: a fixed subset of s ⊕ g, so that one worker fits several tasks.

The Panda tasks share their first 32 observation entries (the robot's joints, hand and fingers) and differ in the
object entries after them. A worker that sees only the shared entries and its sub-goal (``worker_kwargs=dict(
observation_dims=range(32))``) has the same input on Reach, Lift, PickPlace and Stack, so its networks can be
copied from one task's model into another's (:meth:`~sb3_hier.common.hierarchy.HierarchicalAlgorithm.load_worker`).
The selection is a features extractor of the worker's SB3 policy: buffers, hindsight and relabeling keep storing the
whole s ⊕ g, and only the networks look at part of it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

__all__ = ["ObservationSubset"]


class ObservationSubset(BaseFeaturesExtractor):
    """An SB3 features extractor returning ``observation[..., indices]`` (no parameters, nothing in the state dict).

    :param observation_space: a 1-D ``Box`` (the worker's s ⊕ g).
    :param indices: distinct entries to keep, in the order given.
    """

    def __init__(self, observation_space: spaces.Box, indices: Sequence[int]) -> None:
        index_array = np.asarray(list(indices))
        size = int(observation_space.shape[0])
        if index_array.ndim != 1 or index_array.size == 0 or not np.issubdtype(index_array.dtype, np.integer):
            raise ValueError(f"indices={list(indices)!r}: expected a non-empty list of integers")
        if index_array.min() < 0 or index_array.max() >= size or len(np.unique(index_array)) != index_array.size:
            raise ValueError(f"indices={index_array.tolist()}: must be distinct and lie in [0, {size - 1}]")
        super().__init__(observation_space, features_dim=int(index_array.size))
        self.indices_list = index_array.tolist()
        # not persistent: the state dict (what load_worker copies) holds only the networks' weights
        self.indices: th.Tensor
        self.register_buffer("indices", th.as_tensor(index_array, dtype=th.long), persistent=False)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return observations.float().index_select(-1, self.indices)
