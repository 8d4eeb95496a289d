"""Copy a trained worker into another hierarchical model: skill reuse across tasks.

A worker is a goal-reaching skill: "change the goal dims by g". Trained on one task (say Panda Lift, with
hand-displacement sub-goals), it can serve a new manager on another task (Stack) that asks for the same kind of
change, which a flat policy cannot offer. :func:`copy_worker` takes the worker's networks (actor, critics, target
critics) and, where both models learn it, its entropy coefficient; the optimizers start afresh. The two workers must
see inputs of the same meaning: the same number of observation entries (all of them, or
``worker_kwargs["observation_dims"]``) and of goal dims, and the same action space. Which entries those are is the
user's choice; the Panda tasks share their robot entries 0–31, so ``observation_dims=range(32)`` fits all four.
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.save_util import load_from_zip_file

from sb3_hier.common.spaces import FlatObservation

__all__ = ["WorkerWeights", "copy_worker", "read_worker"]

WORKER_PREFIX = "worker."
ENT_COEF_PREFIX = "worker_ent_coef."


@dataclass
class WorkerWeights:
    """A worker as :func:`copy_worker` takes it.

    :param networks: the worker's state dict (actor, critics, target critics), keys without the ``worker.`` prefix.
    :param ent_coef: the worker's entropy-coefficient state (empty for a deterministic worker).
    :param action_space: the model's action space.
    :param observation_entries: how many observation entries the worker sees (beside its goal).
    :param goal_dim: how many goal dims it is given.
    :param source: where it came from, for messages.
    """

    networks: dict[str, th.Tensor]
    ent_coef: dict[str, th.Tensor]
    action_space: spaces.Space
    observation_entries: int
    goal_dim: int
    source: str


def _split(policy_state: dict[str, th.Tensor], source: str) -> tuple[dict[str, th.Tensor], dict[str, th.Tensor]]:
    networks = {k[len(WORKER_PREFIX) :]: v for k, v in policy_state.items() if k.startswith(WORKER_PREFIX)}
    ent_coef = {k[len(ENT_COEF_PREFIX) :]: v for k, v in policy_state.items() if k.startswith(ENT_COEF_PREFIX)}
    if not networks:
        raise ValueError(f"load_worker: {source} holds no worker (not a HierarchicalSAC / HierarchicalDDPG model)")
    return networks, ent_coef


def _zip_path(source: str | pathlib.Path) -> pathlib.Path:
    """A model zip (``.zip`` may be left out), or a run folder holding ``model.zip`` (else ``checkpoint/model.zip``)."""
    path = pathlib.Path(source)
    if path.is_dir():
        for candidate in (path / "model.zip", path / "checkpoint" / "model.zip"):
            if candidate.is_file():
                return candidate
        raise FileNotFoundError(f"load_worker: the folder {path} has neither model.zip nor checkpoint/model.zip")
    if not path.is_file() and path.with_suffix(".zip").is_file():
        path = path.with_suffix(".zip")
    if not path.is_file():
        raise FileNotFoundError(f"load_worker: no saved model at {source}")
    return path


def read_worker(source: Any) -> WorkerWeights:
    """The worker of a hierarchical model, a saved model's zip or a run folder (nothing but the zip is read).

    :param source: a ``HierarchicalSAC`` / ``HierarchicalDDPG`` instance, a path to its zip, or a run folder.
    """
    if hasattr(source, "policy") and hasattr(source, "worker_config"):
        name = f"the {type(source).__name__} model"
        networks, ent_coef = _split(source.policy.state_dict(), name)
        seen = source.worker_config.observation_dims
        entries = source._flat_obs.dim if seen is None else len(seen)
        return WorkerWeights(networks, ent_coef, source.action_space, entries, source.goal_box.dim, name)
    path = _zip_path(source)
    data, params, _ = load_from_zip_file(path, device="cpu")
    if data is None or "policy" not in params or "goal_box" not in data:
        raise ValueError(f"load_worker: {path} is not a saved HierarchicalSAC / HierarchicalDDPG model")
    policy_state: dict[str, th.Tensor] = params["policy"]  # type: ignore[assignment]
    networks, ent_coef = _split(policy_state, str(path))
    seen = (data.get("worker_kwargs") or {}).get("observation_dims")
    entries = FlatObservation(data["observation_space"]).dim if seen is None else len(list(seen))
    return WorkerWeights(networks, ent_coef, data["action_space"], entries, data["goal_box"].dim, str(path))


def _same_action_space(a: spaces.Space, b: spaces.Space) -> bool:
    if not (isinstance(a, spaces.Box) and isinstance(b, spaces.Box)):
        return a == b
    return a.shape == b.shape and np.allclose(a.low, b.low) and np.allclose(a.high, b.high)


def copy_worker(model: Any, source: Any) -> bool:
    """Load ``source``'s worker into ``model`` (see the module docstring); every mismatch raises before anything is
    copied, naming what differs.

    :param model: the hierarchical model that receives the worker.
    :param source: what :func:`read_worker` takes.
    :return: whether the entropy coefficient was copied too: only when both models learn it (a fixed one is the
        receiving model's own ``ent_coef``; DDPG workers have none).
    """
    weights = read_worker(source)
    seen = model.worker_config.observation_dims
    entries = model._flat_obs.dim if seen is None else len(seen)
    if not _same_action_space(weights.action_space, model.action_space):
        raise ValueError(f"load_worker: {weights.source} acts in {weights.action_space}, this model in {model.action_space}")
    if (weights.observation_entries, weights.goal_dim) != (entries, model.goal_box.dim):
        raise ValueError(
            f"load_worker: {weights.source}'s worker sees {weights.observation_entries} observation entries and "
            f"{weights.goal_dim} goal dims, this model's {entries} and {model.goal_box.dim}; give both models the same "
            "worker_kwargs['observation_dims'] (e.g. the entries the two envs share) and goal dims of the same meaning"
        )
    target = model.policy.worker.state_dict()
    if set(target) != set(weights.networks):
        missing, extra = sorted(set(target) - set(weights.networks)), sorted(set(weights.networks) - set(target))
        raise ValueError(
            f"load_worker: {weights.source}'s worker has other networks than this model's (missing {missing[:4]}, "
            f"unexpected {extra[:4]}): a SAC worker goes into HierarchicalSAC, a DDPG one into HierarchicalDDPG, with as many "
            "layers (net_arch) and the same policy_kwargs['layer_norm']"
        )
    shapes = [
        (k, tuple(v.shape), tuple(weights.networks[k].shape))
        for k, v in target.items()
        if v.shape != weights.networks[k].shape
    ]
    if shapes:
        listed = ", ".join(f"{k}: {theirs} there, {ours} here" for k, ours, theirs in shapes[:3])
        raise ValueError(f"load_worker: the workers' layers differ in size ({listed}); use the same net_arch")
    model.policy.worker.load_state_dict(weights.networks)
    ent_coef = model.policy.worker_ent_coef
    # a learned α is part of what the worker learned; a fixed one is this model's own setting (ent_coef=...)
    if ent_coef is None or not ent_coef.learned or "log_ent_coef" not in weights.ent_coef:
        return False
    ent_coef.load_state_dict(weights.ent_coef)
    return True
