"""``overlap_updates_with_env``: run each round of gradient steps while the env computes its next step (speed only).

SB3's ``collect_rollouts`` calls ``env.step(actions)`` = ``step_async`` + ``step_wait``, then ``train()``. With the
overlap on, :class:`OverlappedTraining` makes ``train()`` only record the round, and :class:`OverlappedTrainingVecEnv`
runs it between the next ``step_async`` and ``step_wait``: with a ``SubprocVecEnv`` the env computes in its own
process meanwhile. The number and content of the updates are unchanged; each action is chosen by the networks of
one round earlier.

It wraps an algorithm's ``train()`` from outside, as a mixin placed before the algorithm in the bases
(``class HierarchicalSAC(OverlappedTraining, HierarchicalOffPolicyAlgorithm)``): the update maths knows nothing of
it. On few cores the round and the env process would fight over them, so :class:`CoreSharing` gives the round one
torch thread while the env computes and all of them once it has answered; it notices the answer through forward
hooks on the policy's layers, installed for the round only.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import torch as th
from stable_baselines3.common.type_aliases import MaybeCallback
from stable_baselines3.common.vec_env import SubprocVecEnv, VecEnv, VecEnvWrapper
from torch import nn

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

    The algorithm keeps one per training env across ``collect_rollouts`` calls: constructing a ``VecEnvWrapper`` asks
    every env process for its ``render_mode`` (one pipe round trip each).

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
    thread; one thread leaves the env its core but idles the second core once the env is done. A forward hook on every
    layer of ``networks`` polls the pipes and takes the second core back then. Use as a context manager.

    :param env_answered: the probe from :func:`answered_probe`.
    :param networks: the module whose layers poll (the algorithm's policy).
    """

    def __init__(self, env_answered: EnvAnswered, networks: nn.Module) -> None:
        self._env_answered = env_answered
        self._networks = networks
        self._threads = th.get_num_threads()
        self._sharing = False
        self._hooks: list[Any] = []

    def __enter__(self) -> CoreSharing:
        self._sharing = self._threads > 1 and not self._env_answered()
        if self._sharing:
            th.set_num_threads(1)
            layers = [m for m in self._networks.modules() if isinstance(m, nn.Linear)]
            self._hooks = [layer.register_forward_hook(lambda *_: self.poll()) for layer in layers]
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def poll(self) -> None:
        """Take all threads back if the env process has answered (free when it has not: a pipe poll)."""
        if self._sharing and self._env_answered():
            self.release()

    def release(self) -> None:
        """Restore the thread count of before the round and remove the hooks."""
        for hook in self._hooks:
            hook.remove()
        self._hooks = []
        if self._sharing:
            th.set_num_threads(self._threads)
            self._sharing = False


class OverlappedTraining:
    """Mixin for an SB3 off-policy algorithm with an ``overlap_updates_with_env`` attribute: when it is true, each
    ``train()`` round runs during the next env step instead of after it.

    ``learn()`` runs the last deferred round before returning, so it does exactly the updates SB3 would.
    """

    overlap_updates_with_env: bool
    policy: Any
    _pending_training: tuple[int, int] | None
    _overlapped_env: OverlappedTrainingVecEnv | None

    def train(self, gradient_steps: int, batch_size: int = 256) -> None:
        if not self.overlap_updates_with_env:
            super().train(gradient_steps, batch_size)  # type: ignore[misc]
            return
        pending = getattr(self, "_pending_training", None)
        self._pending_training = ((pending[0] if pending else 0) + gradient_steps, batch_size)

    def collect_rollouts(self, env: VecEnv, *args: Any, **kwargs: Any):
        if self.overlap_updates_with_env:
            # One wrapper per env, not per call: building one asks every env process for its render_mode
            wrapper = getattr(self, "_overlapped_env", None)
            if wrapper is None or wrapper.venv is not env:
                wrapper = self._overlapped_env = OverlappedTrainingVecEnv(env, self.run_pending_training)
            env = wrapper
        return super().collect_rollouts(env, *args, **kwargs)  # type: ignore[misc]

    def run_pending_training(self, env_answered: EnvAnswered | None = None) -> None:
        """Run the deferred round (called while the env steps, and at the end of ``learn``).

        :param env_answered: tells whether the env process has sent its step back. When given (``SubprocVecEnv``),
            the round runs on one torch thread while the env process needs the other core, then on all of them.
        """
        pending = getattr(self, "_pending_training", None)
        if pending is None:
            return
        self._pending_training = None
        if env_answered is None:
            super().train(*pending)  # type: ignore[misc]
        else:
            with CoreSharing(env_answered, self.policy):
                super().train(*pending)  # type: ignore[misc]
        self.policy.set_training_mode(False)  # type: ignore[operator]  # back to acting mode for the next action

    def set_env(self, env: Any, force_reset: bool = True) -> None:
        super().set_env(env, force_reset)  # type: ignore[misc]
        self._overlapped_env = None  # it wraps the previous env

    def learn(self, total_timesteps: int, callback: MaybeCallback = None, *args: Any, **kwargs: Any):
        model = super().learn(total_timesteps, callback, *args, **kwargs)  # type: ignore[misc]
        self.run_pending_training()
        return model

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_pending_training", "_overlapped_env"]  # type: ignore[misc]
