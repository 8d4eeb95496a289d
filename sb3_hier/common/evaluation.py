"""Success-rate evaluation that works for hierarchical and flat SB3 models alike."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th


@contextlib.contextmanager
def seeded_torch(seed: int | None, device: th.device) -> Iterator[None]:
    """Seed torch's sampling inside the block and restore the global generator(s) after it (``None``: untouched), so
    that a seeded stochastic evaluation leaves training's random stream as it was.

    :param seed: the seed, or None to leave torch alone.
    :param device: the model's device (its CUDA generator is forked too).
    """
    if seed is None:
        yield
        return
    devices = [device.index if device.index is not None else th.cuda.current_device()] if device.type == "cuda" else []
    with th.random.fork_rng(devices=devices):
        th.manual_seed(seed)
        yield


def evaluate_success(
    model: Any,
    env: str | gym.Env,
    n_episodes: int = 20,
    seed: int = 10_000,
    deterministic: bool = True,
    manager_deterministic: bool | None = None,
) -> dict[str, float]:
    """Success rate and mean return of ``model`` over ``n_episodes`` seeded episodes.

    Uses ``predict(obs, state, episode_start, deterministic)``, so a hierarchical model's goals live in ``state``
    (fresh at each episode start) and a flat model simply ignores it. An episode counts as a success when
    ``info["is_success"]`` was true at any step (robomimic's convention); ``final_success_rate`` counts only the
    episodes in which it is still true at the last step (the cube still stacked when the episode ends).

    :param model: an SB3 (or sb3_hier) model.
    :param env: a registered env id or an env instance (not closed when given as an instance).
    :param n_episodes: episodes to run.
    :param seed: seed of the first episode; episode k uses ``seed + k`` (the same episodes for every model).
    :param deterministic: deterministic actions.
    :param manager_deterministic: hierarchical models only: the manager's mode when it differs from
        ``deterministic`` (``False`` with ``deterministic=True``: sampled sub-goals, deterministic worker); ``None``
        follows ``deterministic``. Refused for flat models, which have no manager.
    :return: ``success_rate``, ``final_success_rate``, ``mean_return``, ``mean_length`` and ``episodes``.
    """
    kwargs = {}
    if manager_deterministic is not None:
        if not hasattr(getattr(model, "policy", None), "manager"):
            raise TypeError(f"manager_deterministic={manager_deterministic!r}: {type(model).__name__} has no manager")
        kwargs["manager_deterministic"] = manager_deterministic
    own_env = isinstance(env, str)
    eval_env = gym.make(env) if isinstance(env, str) else env
    successes, finals, returns, lengths = [], [], [], []
    try:
        for k in range(n_episodes):
            obs, _ = eval_env.reset(seed=seed + k)
            state, start = None, np.array([True])
            done, total, success, last, steps = False, 0.0, False, False, 0
            while not done:
                action, state = model.predict(obs, state=state, episode_start=start, deterministic=deterministic, **kwargs)
                obs, reward, terminated, truncated, info = eval_env.step(action)
                start = np.array([False])
                total += float(reward)
                steps += 1
                last = bool(info.get("is_success", False))
                success = success or last
                done = terminated or truncated
            successes.append(success)
            finals.append(last)
            returns.append(total)
            lengths.append(steps)
    finally:
        if own_env:
            eval_env.close()
    return {
        "success_rate": float(np.mean(successes)),
        "final_success_rate": float(np.mean(finals)),
        "mean_return": float(np.mean(returns)),
        "mean_length": float(np.mean(lengths)),
        "episodes": n_episodes,
    }
