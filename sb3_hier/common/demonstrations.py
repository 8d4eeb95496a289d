"""Demonstrations: episodes of an expert, recorded, stored in robomimic's hdf5 layout, and read back.

A file holds one group ``data`` (attributes ``total``: transitions, ``env_args``: JSON with ``env_name``, ``type``
and ``env_kwargs``, as robomimic writes them, plus ``env_id``: the gymnasium id) and one group per episode,
``data/demo_<k>``::

    actions        (T, action_dim)   the executed actions, in the env's action units
    rewards        (T,)
    dones          (T,)              1 at the episode's last step (robomimic's meaning)
    terminals      (T,)              1 where the env reported ``terminated`` (no bootstrapping past it)
    obs/<key>      (T, k)            one dataset per observable, named as robosuite names it
    next_obs/<key> (T, k)
    states         (T, n)            MuJoCo states, when the env has a simulator (robomimic replays them)

with attributes ``num_samples`` (T), ``success`` (the task was solved at the last step) and ``seed``. A PandaEnv's
observation is the concatenation of robosuite observables (``robot0_eef_pos``, ``cube_pos``, ...), so it is
stored per observable and reassembled in the env's order when read: a robosuite or robomimic file whose ``obs`` holds
every observable the env reads loads too, whatever else it holds. Any other Box-observation env is stored under one
key, ``obs/flat``. A file without ``terminals`` (robomimic's) is read as episodes that end by time limit, which is
what a robosuite task's horizon is.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from sb3_hier.common.extras import require

__all__ = ["Episode", "collect_demonstrations", "observable_keys", "read_demonstrations", "write_demonstrations"]

FLAT_KEY = "flat"


@dataclass
class Episode:
    """One recorded episode.

    :param observations: s_0 … s_T, ``(T + 1, obs_dim)`` float32 (s_T: the observation after the last action).
    :param actions: a_0 … a_{T−1} as executed, in the env's action units, ``(T, action_dim)`` float32.
    :param rewards: r_0 … r_{T−1}, ``(T,)`` float32.
    :param terminated: whether the last step ended the episode in a terminal state (otherwise it was cut by the time
        limit, and a TD target bootstraps past it).
    :param success: whether the task was solved at the last step.
    :param seed: the reset seed of the episode (-1 when unknown).
    :param states: MuJoCo states before each action, ``(T, n)``, or None.
    """

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminated: bool = False
    success: bool = False
    seed: int = -1
    states: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self.observations = np.asarray(self.observations, dtype=np.float32)
        self.actions = np.asarray(self.actions, dtype=np.float32)
        self.rewards = np.asarray(self.rewards, dtype=np.float32).reshape(-1)
        n = len(self.actions)
        if n < 1 or self.observations.shape[0] != n + 1 or self.rewards.shape[0] != n:
            raise ValueError(
                f"Episode: {self.observations.shape[0]} observations, {n} actions and {self.rewards.shape[0]} rewards; "
                "need T >= 1 actions and rewards and T + 1 observations"
            )

    def __len__(self) -> int:
        return len(self.actions)


def observable_keys(env: gym.Env | Any) -> tuple[str, ...] | None:
    """The robosuite observables an env's flat observation concatenates, in order (None: not a robosuite env).

    :param env: a gymnasium env or wrapper chain.
    """
    keys = getattr(getattr(env, "unwrapped", env), "observable_keys", None)
    return None if keys is None else tuple(keys)


def _split(env: gym.Env, obs: np.ndarray) -> dict[str, np.ndarray]:
    """A ``(T, obs_dim)`` array as one array per stored key."""
    u: Any = env.unwrapped
    keys = observable_keys(env)
    if keys is None:
        return {FLAT_KEY: obs}
    return {key: obs[:, u.obs_indices(name)] for name, key in zip(u.obs_names, keys)}


def collect_demonstrations(
    env: gym.Env,
    n_episodes: int,
    expert: Any | None = None,
    action_noise: float = 0.0,
    seed: int = 0,
) -> list[Episode]:
    """Run an expert for ``n_episodes`` seeded episodes and record them.

    :param env: the env (a PandaEnv for the default expert).
    :param n_episodes: number of episodes; episode ``k`` is reset with ``seed + k``.
    :param expert: anything with ``act(obs) -> action`` and ``reset()`` (default: the env's
        :class:`~sb3_hier.envs.experts.ScriptedExpert`).
    :param action_noise: standard deviation of Gaussian noise added to each expert action, as a fraction of the
        action range's half-width, clipped to the action bounds: imperfect demonstrations. The recorded action is
        the executed (noisy) one.
    :param seed: base seed of the episodes and of the noise.
    :return: the episodes, failures included (see :attr:`Episode.success`).
    """
    if isinstance(n_episodes, bool) or not isinstance(n_episodes, (int, np.integer)) or n_episodes < 1:
        raise ValueError(f"n_episodes={n_episodes!r}: must be an int >= 1")
    if not isinstance(action_noise, (int, float)) or not 0.0 <= action_noise <= 1.0:
        raise ValueError(f"action_noise={action_noise!r}: must be a number in [0, 1] (fraction of the action range)")
    if not isinstance(env.action_space, gym.spaces.Box) or not isinstance(env.observation_space, gym.spaces.Box):
        raise TypeError("collect_demonstrations needs Box observation and action spaces")
    if expert is None:
        from sb3_hier.envs.experts import ScriptedExpert

        expert = ScriptedExpert(env)
    low, high = env.action_space.low, env.action_space.high
    half = (high - low) / 2.0
    rng = np.random.default_rng(seed)
    sim = getattr(env.unwrapped, "sim", None)
    episodes = []
    for k in range(n_episodes):
        obs, info = env.reset(seed=seed + k)
        expert.reset()
        observations, actions, rewards, states = [obs], [], [], []
        terminated = truncated = False
        while not (terminated or truncated):
            if sim is not None:
                states.append(np.asarray(sim.get_state().flatten(), dtype=np.float64))
            action = np.asarray(expert.act(obs), dtype=np.float32)
            if action_noise > 0:
                action = np.clip(action + rng.normal(0.0, action_noise, size=action.shape) * half, low, high)
            obs, reward, terminated, truncated, info = env.step(action)
            observations.append(obs)
            actions.append(action)
            rewards.append(float(reward))
        episodes.append(
            Episode(
                np.stack(observations),
                np.stack(actions),
                np.asarray(rewards),
                terminated=bool(terminated),
                success=bool(info.get("is_success", False)),
                seed=seed + k,
                states=np.stack(states) if states else None,
            )
        )
    return episodes


def write_demonstrations(
    path: str | Path,
    episodes: Sequence[Episode],
    env: gym.Env,
    env_id: str = "",
    env_kwargs: dict[str, Any] | None = None,
) -> Path:
    """Write ``episodes`` to ``path`` in the layout of the module docstring (atomically: a temp file, then a rename).

    :param path: the hdf5 file.
    :param episodes: the episodes.
    :param env: the env they were recorded in (its observation layout names the datasets).
    :param env_id: the gymnasium id, recorded in the file.
    :param env_kwargs: the env's keyword arguments, recorded in the file (robomimic's ``env_args``).
    :return: the path.
    """
    with require("robosuite", feature="demonstration files (hdf5)"):
        import h5py

    if len(episodes) == 0:
        raise ValueError("write_demonstrations: no episodes to write")
    _check_json_kwargs(env_kwargs or {})
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    u: Any = env.unwrapped
    env_args = {"env_name": getattr(u, "robosuite_name", type(u).__name__), "type": 1, "env_kwargs": env_kwargs or {}}
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as f:
            data = f.create_group("data")
            data.attrs["total"] = int(sum(len(e) for e in episodes))
            data.attrs["env_args"] = json.dumps(env_args)
            data.attrs["env_id"] = env_id
            for k, ep in enumerate(episodes):
                g = data.create_group(f"demo_{k}")
                g.attrs["num_samples"] = len(ep)
                g.attrs["success"] = bool(ep.success)
                g.attrs["seed"] = int(ep.seed)
                g.create_dataset("actions", data=ep.actions)
                g.create_dataset("rewards", data=ep.rewards)
                dones = np.zeros(len(ep), dtype=np.int64)
                dones[-1] = 1
                g.create_dataset("dones", data=dones)
                terminals = np.zeros(len(ep), dtype=np.int64)
                terminals[-1] = int(ep.terminated)
                g.create_dataset("terminals", data=terminals)
                for group, rows in (("obs", ep.observations[:-1]), ("next_obs", ep.observations[1:])):
                    for key, value in _split(env, rows).items():
                        g.create_dataset(f"{group}/{key}", data=value)
                if ep.states is not None:
                    g.create_dataset("states", data=ep.states)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def _check_json_kwargs(env_kwargs: dict[str, Any]) -> None:
    # The file is read back by ``recorded_env`` (``demos info`` without ``--env``), so a kwarg that JSON would turn
    # into its string is refused here rather than recorded as something the env cannot be rebuilt from.
    def plain(value: Any) -> bool:
        if value is None or isinstance(value, (bool, int, float, str)):
            return True
        if isinstance(value, (list, tuple)):
            return all(plain(v) for v in value)
        if isinstance(value, dict):
            return all(isinstance(k, str) and plain(v) for k, v in value.items())
        return False

    for key, value in env_kwargs.items():
        if not plain(value):
            raise TypeError(
                f"env_kwargs[{key!r}] = {value!r} ({type(value).__name__}) cannot be recorded in a demonstrations file: "
                "allowed are None, bool, int, float, str and lists / tuples / dicts of them"
            )


def recorded_env(path: str | Path) -> tuple[str, dict[str, Any]]:
    """The env id and keyword arguments a demonstration file was recorded with (``""`` and ``{}`` when the file does
    not say: a robosuite or robomimic dataset names its robosuite env, not a gymnasium id).

    :raises FileNotFoundError: no such file.
    """
    with require("robosuite", feature="demonstration files (hdf5)"):
        import h5py

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"demonstrations file {str(path)!r} does not exist")
    with h5py.File(path, "r") as f:
        attrs = f["data"].attrs if "data" in f else {}
        env_id = attrs.get("env_id", "")
        env_args = json.loads(attrs.get("env_args", "{}"))
    return str(env_id), dict(env_args.get("env_kwargs") or {})


def _episode_groups(data: Any) -> list[str]:
    # demo_0, demo_1, ..., demo_10 in numeric order (robomimic's own sort)
    names = [n for n in data.keys() if n.startswith("demo_")]
    return sorted(names, key=lambda n: int(n.split("_", 1)[1]) if n.split("_", 1)[1].isdigit() else n)


def read_demonstrations(path: str | Path, env: gym.Env | Any, max_episodes: int | None = None) -> list[Episode]:
    """Read the episodes of a demonstration file as observations of ``env``.

    :param path: an hdf5 file in the layout of the module docstring (ours, robosuite's or robomimic's).
    :param env: the env to learn in (anything with its spaces and ``observable_keys``): its observables are gathered
        from the file in its order, and the file's action size must be its action size.
    :param max_episodes: read at most this many episodes (the first ones).
    :raises FileNotFoundError: no such file.
    :raises ValueError: the file lacks ``data/demo_*`` groups, an observable the env needs, or has another action
        or observation size.
    """
    with require("robosuite", feature="demonstration files (hdf5)"):
        import h5py

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"demonstrations file {str(path)!r} does not exist")
    keys = observable_keys(env) or (FLAT_KEY,)
    obs_dim = int(np.prod(env.observation_space.shape or ()))
    action_dim = int(np.prod(env.action_space.shape or ()))
    episodes = []
    with h5py.File(path, "r") as f:
        if "data" not in f or not _episode_groups(f["data"]):
            raise ValueError(f"{path}: no data/demo_<k> groups (expected robomimic's hdf5 layout)")
        for name in _episode_groups(f["data"])[:max_episodes]:
            g = f["data"][name]
            missing = [key for key in keys if f"obs/{key}" not in g or f"next_obs/{key}" not in g]
            if missing:
                raise ValueError(
                    f"{path}: {name} lacks the observables {missing} that {env.spec.id if env.spec else 'the env'} reads "
                    f"(it has {sorted(g['obs'].keys()) if 'obs' in g else []})"
                )
            obs = np.concatenate(
                [np.asarray(g["obs"][key], dtype=np.float32).reshape(len(g["actions"]), -1) for key in keys], 1
            )
            last = np.concatenate([np.asarray(g["next_obs"][key][-1], dtype=np.float32).ravel() for key in keys])
            actions = np.asarray(g["actions"], dtype=np.float32)
            if obs.shape[1] != obs_dim or actions.shape[1:] != (action_dim,):
                raise ValueError(
                    f"{path}: {name} has observations of size {obs.shape[1]} and actions of shape {actions.shape[1:]}; "
                    f"the env has {obs_dim} and ({action_dim},)"
                )
            terminals = np.asarray(g["terminals"]) if "terminals" in g else np.zeros(len(actions))
            episodes.append(
                Episode(
                    np.concatenate([obs, last[None]]),
                    actions,
                    np.asarray(g["rewards"]),
                    terminated=bool(terminals[-1]),
                    success=bool(g.attrs.get("success", False)),
                    seed=int(g.attrs.get("seed", -1)),
                    states=np.asarray(g["states"]) if "states" in g else None,
                )
            )
    return episodes
