"""Demonstrations in a model's replay buffers, with a fixed share of every minibatch drawn from them.

``load_demonstrations(model, "demos.hdf5", demo_fraction=0.25)`` works for SB3's SAC / TD3 / DDPG and for the
hierarchies here:

* **flat algorithms**: the model's :class:`~stable_baselines3.common.buffers.ReplayBuffer` becomes a
  :class:`DemoReplayBuffer` (same online rows) holding the demo transitions (s, a, r, s', terminated) beside them.
* **hierarchies**: both levels. The demo is cut into the manager's c-step windows from its first step; the
  manager's action at a window's start is the change the demo made over it, s_{t+k}[dims] − s_t[dims] clipped to the
  goal range, less ``action_margin`` (HAC's hindsight action: the sub-goal that the demo reached), stored with the
  window as a manager transition (reward: ``manager_kwargs["reward_scale"]`` × the window's env rewards) in the
  manager buffer's own demo part. The worker's transitions carry that goal, moved with the state (g' = s + g − s'),
  and the worker's reward of the algorithm (intrinsic reward, plus ``env_reward_weight`` × the env reward).

Each minibatch then holds ``round(demo_fraction × batch_size)`` demo rows and the rest online rows (RLPD's symmetric
sampling is ``demo_fraction=0.5``; DDPGfD mixes them in one buffer). The demo rows live inside the buffers, so
``save_replay_buffer`` / ``load_replay_buffer`` (and ``sb3-hier train --resume``) keep them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from sb3_hier.common.demonstrations import Episode, read_demonstrations
from sb3_hier.common.goals import goal_transition, intrinsic_reward

__all__ = ["DemoReplayBuffer", "demo_rows", "load_demonstrations"]


def _check_fraction(demo_fraction: Any) -> float:
    if isinstance(demo_fraction, bool) or not isinstance(demo_fraction, (int, float)) or not 0.0 <= demo_fraction < 1.0:
        raise ValueError(f"demo_fraction={demo_fraction!r}: must be a number in [0, 1) (the share of each batch)")
    return float(demo_fraction)


def demo_rows(demo_fraction: float, batch_size: int, n_demos: int, n_online: int) -> int:
    """How many rows of a minibatch come from the demonstrations: ``round(demo_fraction × batch_size)``, all of them
    while no online row is stored yet, none while no demo is.

    :param demo_fraction: the share.
    :param batch_size: the minibatch size.
    :param n_demos: stored demo transitions.
    :param n_online: stored online transitions.
    """
    if n_demos == 0:
        return 0
    if n_online == 0:
        return batch_size
    return int(round(demo_fraction * batch_size))


def _cat(first: Any, second: Any) -> Any:
    """Two batches of the same NamedTuple type as one (fields that are None in both stay None)."""
    fields = []
    for a, b in zip(first, second):
        fields.append(None if a is None and b is None else th.cat([a, b], dim=0))
    return type(first)(*fields)


class DemoReplayBuffer(ReplayBuffer):
    """SB3's :class:`~stable_baselines3.common.buffers.ReplayBuffer` with demonstration transitions kept apart and
    a fixed share of each :meth:`sample` drawn from them (see the module docstring).

    Usable as ``replay_buffer_class=DemoReplayBuffer, replay_buffer_kwargs=dict(demo_fraction=0.5)`` followed by
    :func:`load_demonstrations`; that function also converts a model's plain ``ReplayBuffer`` in place.

    :param demo_fraction: share of every minibatch drawn from the demonstrations, in [0, 1).
    """

    demos: ReplayBuffer | None

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        demo_fraction: float = 0.25,
    ) -> None:
        super().__init__(
            buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage, handle_timeout_termination
        )
        self.demo_fraction = _check_fraction(demo_fraction)
        self.demos = None

    @classmethod
    def from_buffer(cls, buffer: ReplayBuffer, demo_fraction: float) -> DemoReplayBuffer:
        """The same buffer (its online rows untouched) as a :class:`DemoReplayBuffer`.

        :param buffer: a plain SB3 ``ReplayBuffer`` (or a DemoReplayBuffer, whose share is then updated).
        :param demo_fraction: the share of demo rows per minibatch.
        :raises TypeError: for other buffer classes (``DictReplayBuffer``, ``HerReplayBuffer``, ...).
        """
        if isinstance(buffer, DemoReplayBuffer):
            buffer.demo_fraction = _check_fraction(demo_fraction)
            return buffer
        if type(buffer) is not ReplayBuffer:
            raise TypeError(
                f"demonstrations go into SB3's ReplayBuffer (Box observations); this model uses {type(buffer).__name__}"
            )
        new = cls.__new__(cls)
        new.__dict__.update(buffer.__dict__)
        new.demo_fraction = _check_fraction(demo_fraction)
        new.demos = None
        return new

    def add_demonstrations(
        self,
        observations: np.ndarray,
        next_observations: np.ndarray,
        actions: np.ndarray,
        rewards: np.ndarray,
        terminated: np.ndarray,
        truncated: np.ndarray,
    ) -> None:
        """Store demo transitions (appended to those already stored), one row each.

        :param observations: ``(n, *obs_shape)``, as the buffer stores observations.
        :param next_observations: ``(n, *obs_shape)``.
        :param actions: ``(n, action_dim)``, scaled as the buffer stores actions (SAC/TD3: to [-1, 1]).
        :param rewards: ``(n,)``.
        :param terminated: ``(n,)``: the transition ended the episode in a terminal state.
        :param truncated: ``(n,)``: the episode was cut by its time limit there (the target still bootstraps).
        """
        n = len(actions)
        old = self.demos
        n_old = 0 if old is None else old.size()
        demos = ReplayBuffer(n_old + n, self.observation_space, self.action_space, self.device, n_envs=1)
        for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
            target = getattr(demos, name)
            if old is not None:
                target[:n_old] = getattr(old, name)[:n_old]
        demos.observations[n_old:, 0] = observations
        demos.next_observations[n_old:, 0] = next_observations
        demos.actions[n_old:, 0] = np.asarray(actions).reshape(n, -1)
        demos.rewards[n_old:, 0] = np.asarray(rewards).reshape(n)
        done = np.asarray(terminated, dtype=bool) | np.asarray(truncated, dtype=bool)
        demos.dones[n_old:, 0] = done.reshape(n)
        demos.timeouts[n_old:, 0] = np.asarray(truncated, dtype=np.float32).reshape(n)
        demos.pos, demos.full = 0, True
        self.demos = demos

    def n_demo_rows(self, batch_size: int) -> int:
        """Rows of a ``batch_size`` minibatch that :meth:`sample` draws from the demonstrations (:func:`demo_rows`)."""
        n_demos = 0 if self.demos is None else self.demos.size()
        return demo_rows(self.demo_fraction, batch_size, n_demos, self.size())

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> ReplayBufferSamples:
        """Online rows first, then ``n_demo_rows(batch_size)`` demo rows (each drawn uniformly with replacement)."""
        k = self.n_demo_rows(batch_size)
        if k == 0:
            return super().sample(batch_size, env)
        assert self.demos is not None
        demo = self.demos.sample(k, env)
        return demo if k == batch_size else _cat(super().sample(batch_size - k, env), demo)


def load_demonstrations(
    model: BaseAlgorithm,
    source: str | Path | list[Episode],
    demo_fraction: float = 0.25,
    max_episodes: int | None = None,
    action_margin: float = 0.0,
) -> int:
    """Put demonstrations into ``model``'s replay buffers (both levels of a hierarchy; see the module docstring).

    Call it after constructing the model and before ``learn()``; calling it again adds more. Observations must be
    the env's flat Box observations.

    :param model: an SB3 off-policy algorithm with a Box-observation ``ReplayBuffer`` (SAC, TD3, DDPG) or a
        :class:`~sb3_hier.common.hierarchy.HierarchicalOffPolicyAlgorithm`.
    :param source: an hdf5 file (:func:`~sb3_hier.common.demonstrations.read_demonstrations`, read against the
        model's env) or recorded episodes.
    :param demo_fraction: share of each minibatch (of each level) drawn from the demonstrations, in [0, 1).
    :param max_episodes: use at most this many episodes of a file.
    :param action_margin: store the demo actions (and a hierarchy's hindsight sub-goals), scaled to [-1, 1], clipped
        to [-1 + m, 1 - m]. A tanh-squashed policy never produces ±1 exactly, so demo actions on the bounds (the
        scripted expert's gripper command, clipped noisy actions) pull its mean towards infinity, where its
        log-likelihood and a learned entropy coefficient blow up; a margin keeps them reachable. 0: stored as recorded.
    :return: the number of demo transitions stored.
    """
    from sb3_hier.common.hierarchy import HierarchicalOffPolicyAlgorithm

    fraction = _check_fraction(demo_fraction)
    if isinstance(action_margin, bool) or not isinstance(action_margin, (int, float)) or not 0.0 <= action_margin < 1.0:
        raise ValueError(f"action_margin={action_margin!r}: must be a number in [0, 1) (scaled action units)")
    bound = 1.0 - float(action_margin)
    if not isinstance(model.observation_space, spaces.Box) or not isinstance(model.action_space, spaces.Box):
        raise TypeError(
            f"load_demonstrations needs Box observation and action spaces; the model has {model.observation_space} "
            f"and {model.action_space}"
        )
    episodes = _episodes(model, source, max_episodes)
    replay_buffer = getattr(model, "replay_buffer", None)
    if replay_buffer is None:
        raise TypeError(f"load_demonstrations needs an off-policy algorithm with a replay buffer, not {type(model).__name__}")
    buffer = DemoReplayBuffer.from_buffer(replay_buffer, fraction)
    model.replay_buffer = buffer  # type: ignore[attr-defined]
    if isinstance(model, HierarchicalOffPolicyAlgorithm):
        return _load_hierarchical(model, buffer, episodes, fraction, bound)
    obs = np.concatenate([e.observations[:-1] for e in episodes])
    next_obs = np.concatenate([e.observations[1:] for e in episodes])
    actions = np.clip(model.policy.scale_action(np.concatenate([e.actions for e in episodes])), -bound, bound)
    terminated, truncated = _episode_ends(episodes)
    buffer.add_demonstrations(obs, next_obs, actions, np.concatenate([e.rewards for e in episodes]), terminated, truncated)
    return len(actions)


def _episodes(model: BaseAlgorithm, source: str | Path | list[Episode], max_episodes: int | None) -> list[Episode]:
    if isinstance(source, (str, Path)):
        env = model.get_env()
        if env is None:
            raise ValueError("load_demonstrations(model, path): the model has no env to read the file's observations for")
        episodes = read_demonstrations(source, _EnvView(env), max_episodes)
    else:
        episodes = list(source)[:max_episodes]
    if not episodes:
        raise ValueError("load_demonstrations: no episodes")
    obs_dim = int(np.prod(model.observation_space.shape))  # type: ignore[arg-type]
    action_dim = int(np.prod(model.action_space.shape))  # type: ignore[arg-type]
    for e in episodes:
        if e.observations.shape[1:] != (obs_dim,) or e.actions.shape[1:] != (action_dim,):
            raise ValueError(
                f"load_demonstrations: an episode has observations {e.observations.shape[1:]} and actions "
                f"{e.actions.shape[1:]}; the model has ({obs_dim},) and ({action_dim},)"
            )
    return episodes


class _EnvView:
    """The first sub-env of a VecEnv as read_demonstrations needs it (spaces, layout, spec)."""

    def __init__(self, vec_env: Any) -> None:
        self.observation_space = vec_env.observation_space
        self.action_space = vec_env.action_space
        self.spec = None
        keys = vec_env.get_attr("observable_keys", [0])[0] if vec_env.has_attr("observable_keys") else None
        self.observable_keys = keys

    @property
    def unwrapped(self) -> _EnvView:
        return self


def _episode_ends(episodes: list[Episode]) -> tuple[np.ndarray, np.ndarray]:
    """Per transition: terminated (the episode's terminal step) and truncated (its last step otherwise)."""
    terminated, truncated = [], []
    for e in episodes:
        last = np.zeros(len(e), dtype=bool)
        last[-1] = True
        terminated.append(last & e.terminated)
        truncated.append(last & (not e.terminated))
    return np.concatenate(terminated), np.concatenate(truncated)


def _load_hierarchical(model: Any, buffer: DemoReplayBuffer, episodes: list[Episode], fraction: float, bound: float) -> int:
    """Both levels of a hierarchy: manager windows with hindsight goals, worker transitions that pursue them."""
    from sb3_hier.common.buffers import ManagerSegmentBuffer

    box, worker, manager, c = model.goal_box, model.worker_config, model.manager_config, model.manager_period
    if box.pending:
        raise ValueError(
            "load_demonstrations: goal_range is still to be measured (goal_range='auto' without the env's goal_spec); "
            "give goal_range a number, or load the demonstrations after the warm-up"
        )
    dims, half_range = box.dims, box.half_range
    n_windows = sum(-(-len(e) // c) for e in episodes)
    demos = ManagerSegmentBuffer(
        n_windows, obs_dim=model._flat_obs.dim, goal_dim=box.dim, action_dim=int(np.prod(model.action_space.shape)),
        segment_length=c, n_envs=1, device=model.device,
    )  # fmt: skip
    rows: dict[str, list[np.ndarray]] = {k: [] for k in ("obs", "next_obs", "actions", "rewards", "terminated", "truncated")}
    for e in episodes:
        s, actions, T = e.observations, np.clip(model.policy.scale_action(e.actions), -bound, bound), len(e)
        goals = np.zeros((T + 1, box.dim), dtype=np.float32)
        for t0 in range(0, T, c):
            k = min(c, T - t0)
            goals[t0] = np.clip(s[t0 + k, dims] - s[t0, dims], -bound * half_range, bound * half_range)
            for t in range(t0, t0 + k):
                goals[t + 1] = goal_transition(s[t : t + 1], goals[t : t + 1], s[t + 1 : t + 2], dims)[0]
            demos.start_segment(np.array([0]), s[t0 : t0 + 1], goals[t0 : t0 + 1])
            for t in range(t0, t0 + k):
                demos.record_step(s[t : t + 1], actions[t : t + 1], manager.reward_scale * e.rewards[t : t + 1])
            end = t0 + k == T
            demos.end_segment(0, s[t0 + k], terminated=end and e.terminated, truncated=end and not e.terminated)
        # the worker transitions of the episode, each under the goal it was pursuing (the window's goal moved along)
        reward = worker.intrinsic_reward_scale * intrinsic_reward(s[:-1], goals[:-1], s[1:], dims)
        reward = reward + worker.env_reward_weight * e.rewards
        # a new window's goal replaces the moved one at its first step, as a manager decision does online
        next_goals = goal_transition(s[:-1], goals[:-1], s[1:], dims)
        rows["obs"].append(model.policy.worker_input_np(s[:-1], goals[:-1]))
        rows["next_obs"].append(model.policy.worker_input_np(s[1:], next_goals))
        rows["actions"].append(actions)
        rows["rewards"].append(reward.astype(np.float32))
        terminated, truncated = _episode_ends([e])
        # HIRO's worker bootstraps through the env's termination: its target then ends only at the time limit
        rows["terminated"].append(terminated & (not worker.bootstraps_through_termination))
        rows["truncated"].append(truncated)
    buffer.add_demonstrations(*(np.concatenate(rows[k]) for k in rows))
    model.manager_buffer.add_demonstrations(demos, fraction)
    return sum(len(e) for e in episodes)
