"""The objective of a trial: train with :func:`sb3_hier.experiments.train.train`, report evaluations, prune.

The value is the evaluation success rate with the return as tie-break: ``success + 1e-3 · r / (1 + |r|)``
(the squashed return moves the value by less than 1e-3, i.e. less than one episode's success in any evaluation of
up to 500 episodes). It is reported to the pruner after every evaluation of the run (``n_evaluations`` evenly spaced,
the last at the end). A run whose weights, losses or evaluation turn non-finite, or whose env raises, is recorded as
FAIL with its reason in the ``failure`` user attribute, and the study goes on.
"""

from __future__ import annotations

import math
import os
import re
import shlex
import socket
import traceback
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sb3_hier.common.extras import require
from sb3_hier.tuning.spaces import search_space

with require("tune", feature=__name__):
    import optuna

#: user attribute holding why a trial failed (a trial with it counts towards ``--trials``; a killed one does not)
FAILURE_ATTR = "failure"
#: user attribute of an enqueued trial: hyperparameters applied over the sampled ones (e.g. a known config)
HPARAMS_ATTR = "hparams"
#: user attribute set when the trial was stopped by Ctrl-C (it does not count; a resumed study reruns the slot)
INTERRUPTED_ATTR = "interrupted"


class TrialDiverged(RuntimeError):
    """Training produced non-finite values (weights, losses or evaluation)."""


def score(success_rate: float, mean_return: float) -> float:
    """``success + 1e-3 · r / (1 + |r|)``: success rate first, return only to break ties.

    :param success_rate: evaluation success rate in [0, 1].
    :param mean_return: evaluation mean return.
    """
    return float(success_rate) + 1e-3 * float(mean_return) / (1.0 + abs(float(mean_return)))


def jsonable(value: Any) -> Any:
    """``value`` with tuples as lists and numpy scalars as Python numbers (for user attributes and YAML)."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    return repr(value)


def _check_finite_weights(model: Any, step: int) -> None:
    import torch as th

    for name, p in model.policy.named_parameters():
        if not bool(th.isfinite(p).all()):
            raise TrialDiverged(f"non-finite network weights ({name}) at step {step}")


class _ModelGrabber(BaseCallback):
    """Puts the model being trained into ``holder["model"]`` (the evaluation hook checks its weights)."""

    def __init__(self, holder: dict[str, Any]) -> None:
        super().__init__()
        self.holder = holder

    def _on_training_start(self) -> None:
        self.holder["model"] = self.model

    def _on_step(self) -> bool:
        return True


class Objective:
    """Callable Optuna objective for one algorithm and env.

    :param algo: ``hsac``, ``hddpg``, ``sac`` or ``ddpg``.
    :param env: registered env id.
    :param out: folder for the trials' run folders (``trial_0007/``).
    :param timesteps: env steps per trial.
    :param n_evaluations: evaluations per trial (each reported to the pruner).
    :param eval_episodes: episodes per evaluation.
    :param config: base hyperparameter file (default ``zoo_configs/<algo>.yml``).
    :param fixed: hyperparameters held fixed (not searched), applied over the sampled ones.
    :param env_kwargs: env constructor kwargs.
    :param seed: seed of every trial's training (the same for all trials, so they differ only in hyperparameters).
    :param eval_seed: seed of the first evaluation episode.
    :param goal_ranges: the env's goal-spec ranges (searched as a scale for hierarchical algorithms).
    :param keep_models: keep each trial's ``model.zip``.
    """

    def __init__(
        self,
        algo: str,
        env: str,
        out: str | Path,
        timesteps: int,
        n_evaluations: int = 4,
        eval_episodes: int = 10,
        config: str | Path | None = None,
        fixed: Mapping[str, Any] | None = None,
        env_kwargs: Mapping[str, Any] | None = None,
        seed: int = 0,
        eval_seed: int = 10_000,
        goal_ranges: list[float] | None = None,
        keep_models: bool = True,
    ) -> None:
        self.algo = algo
        self.space = search_space(algo)
        self.env = env
        self.out = Path(out)
        if not (isinstance(timesteps, int) and timesteps > 0):
            raise ValueError(f"--timesteps {timesteps!r}: must be a positive integer")
        if not (isinstance(n_evaluations, int) and 1 <= n_evaluations <= timesteps):
            raise ValueError(f"--n-evaluations {n_evaluations!r}: must be an integer in 1..--timesteps ({timesteps})")
        if not (isinstance(eval_episodes, int) and eval_episodes >= 1):
            raise ValueError(f"--eval-episodes {eval_episodes!r}: must be an integer >= 1")
        self.timesteps = timesteps
        self.n_evaluations = n_evaluations
        self.eval_episodes = eval_episodes
        self.config = config
        self.fixed = dict(fixed or {})
        self.env_kwargs = dict(env_kwargs or {})
        self.seed = seed
        self.eval_seed = eval_seed
        self.goal_ranges = goal_ranges
        self.keep_models = keep_models
        #: called first thing in each trial (the tuner releases its claim lock there)
        self.on_trial_start: Callable[[], None] | None = None

    @property
    def eval_freq(self) -> int:
        """Env steps between evaluations (the last evaluation is at the end of the run)."""
        return max(1, math.ceil(self.timesteps / self.n_evaluations))

    def hyperparameters(self, trial: optuna.Trial) -> dict[str, Any]:
        """Sample the trial's hyperparameters, then apply the fixed ones and the trial's ``hparams`` user attribute."""
        additional = {"fixed": set(self.fixed), "goal_ranges": None if "goal_range" in self.fixed else self.goal_ranges}
        hp = self.space.sample(trial, None, 1, additional)
        hp.update(self.fixed)
        hp.update(trial.user_attrs.get(HPARAMS_ATTR) or {})
        return hp

    def __call__(self, trial: optuna.Trial) -> float:
        """Run one trial; return its value (raises ``TrialPruned`` when pruned)."""
        if self.on_trial_start is not None:
            self.on_trial_start()
        try:
            return self._run(trial)
        except KeyboardInterrupt:
            trial.set_user_attr(INTERRUPTED_ATTR, True)
            raise

    def _run(self, trial: optuna.Trial) -> float:
        from sb3_hier.experiments.train import train

        hp = self.hyperparameters(trial)
        trial.set_user_attr("hyperparams", jsonable(hp))
        run_dir = self.out / "trials" / f"trial_{trial.number:04d}"
        trial.set_user_attr("run_dir", str(run_dir))
        trial.set_user_attr("worker", f"{socket.gethostname()}:{os.getpid()}")
        holder: dict[str, Any] = {}

        def on_evaluation(row: dict[str, float]) -> None:
            step = int(row["timesteps"])
            if not (math.isfinite(row["mean_return"]) and math.isfinite(row["success_rate"])):
                raise TrialDiverged(f"non-finite evaluation at step {step}: return {row['mean_return']}")
            model = holder.get("model")
            if model is not None:
                _check_finite_weights(model, step)
            value = score(row["success_rate"], row["mean_return"])
            trial.report(value, step)
            if step < self.timesteps and trial.should_prune():
                raise optuna.TrialPruned(f"pruned at step {step}: value {value:.4f} (success {row['success_rate']:.2f})")

        try:
            res = train(
                self.algo,
                self.env,
                run_dir,
                timesteps=self.timesteps,
                seed=self.seed,
                config=self.config,
                hparams=hp,
                env_kwargs=self.env_kwargs,
                eval_freq=self.eval_freq,
                eval_episodes=self.eval_episodes,
                eval_seed=self.eval_seed,
                checkpoint=False,
                resume=False,
                threads=None,
                callbacks=[_ModelGrabber(holder)],
                on_evaluation=on_evaluation,
                command=shlex.join(["sb3-hier", "tune", "(trial)", str(trial.number)]),
            )
            if res.final is None:  # pragma: no cover - train always evaluates at the end
                raise TrialDiverged("no evaluation")
            if res.model is not None:
                _check_finite_weights(res.model, int(res.final["timesteps"]))
        except optuna.TrialPruned:
            raise
        except Exception as e:
            text = f"{type(e).__name__}: {e}"
            kind = "diverged" if isinstance(e, TrialDiverged) or re.search(r"\b(nan|inf)\b", text.lower()) else "error"
            trial.set_user_attr(FAILURE_ATTR, f"{kind}: {text}"[:1000])
            trial.set_user_attr("traceback", traceback.format_exc()[-2000:])
            raise
        final = res.final
        assert final is not None
        if not self.keep_models:
            (run_dir / "model.zip").unlink(missing_ok=True)
        trial.set_user_attr("success_rate", final["success_rate"])
        trial.set_user_attr("mean_return", final["mean_return"])
        return score(final["success_rate"], final["mean_return"])
