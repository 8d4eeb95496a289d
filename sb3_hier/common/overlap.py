"""``overlap_updates_with_env``: run each round of gradient steps while the env computes its next step (speed only).

SB3's ``collect_rollouts`` calls ``env.step(actions)`` = ``step_async`` + ``step_wait``, then ``train()``. With the
overlap on, ``train()`` only records the round, and :class:`OverlappedTrainingVecEnv` runs it between the next
``step_async`` and ``step_wait``: with a ``SubprocVecEnv`` the env computes in its own process meanwhile. The
number and content of the updates are unchanged; each action is chosen by the networks of one round earlier.

On few cores, the round and the env process would fight over them: :class:`CoreSharing` gives the round one torch
thread while the env computes and all of them once it has answered. The update functions call a ``poll``
callback (:meth:`CoreSharing.poll`) at safe points (between layers or phases) to notice the answer.
"""

from __future__ import annotations

from collections.abc import Callable

import torch as th
from stable_baselines3.common.vec_env import SubprocVecEnv, VecEnv, VecEnvWrapper

#: a no-wait "has every env process sent its step back?" check (see :func:`answered_probe`)
EnvAnswered = Callable[[], bool]


def answered_probe(venv: VecEnv) -> EnvAnswered | None:
    """A no-wait "has every env process answered?" check for a (wrapped) ``SubprocVecEnv``, else ``None``.

    :param venv: the vec env, possibly wrapped.
    """
    while isinstance(venv, VecEnvWrapper):
        venv = venv.venv
    if not isinstance(venv, SubprocVecEnv):
        return None  # an in-process env computes inside step_wait: there is no second process to share cores with
    remotes = venv.remotes
    return lambda: all(remote.poll() for remote in remotes)


class OverlappedTrainingVecEnv(VecEnvWrapper):
    """Runs the deferred gradient steps between ``step_async`` and ``step_wait`` of the wrapped vec env.

    The algorithm builds one per training env and keeps it across ``collect_rollouts`` calls: constructing a
    ``VecEnvWrapper`` asks every env process for its ``render_mode`` (one pipe round trip each).

    :param venv: the training env.
    :param run_pending_training: runs the deferred round, given the env's :func:`answered_probe` (or ``None``).
    """

    def __init__(self, venv: VecEnv, run_pending_training: Callable[[EnvAnswered | None], None]) -> None:
        super().__init__(venv)
        self._run_pending_training = run_pending_training
        self._env_answered = answered_probe(venv)

    def reset(self):  # type: ignore[override]
        return self.venv.reset()

    def step_wait(self):  # type: ignore[override]
        self._run_pending_training(self._env_answered)
        return self.venv.step_wait()


class CoreSharing:
    """Torch threads during an overlapped round: one while the env process computes, all once it has answered.

    With 2 cores, 2 torch threads plus the env process oversubscribe them and every matmul waits for its slowest
    thread (docs/benchmarks.md §1b); one thread leaves the env its core but idles the second core once the env is
    done. Polling the pipes between update phases takes the second core back then.

    :param env_answered: the probe from :func:`answered_probe`.
    """

    def __init__(self, env_answered: EnvAnswered) -> None:
        self._env_answered = env_answered
        self._threads = th.get_num_threads()
        self._sharing = self._threads > 1 and not env_answered()
        if self._sharing:
            th.set_num_threads(1)

    def poll(self) -> None:
        """Take all threads back if the env process has answered (free when it has not: a pipe poll)."""
        if self._sharing and self._env_answered():
            self.release()

    def release(self) -> None:
        """Restore the thread count of before the round."""
        if self._sharing:
            th.set_num_threads(self._threads)
            self._sharing = False
