"""The options of each level, grouped as SB3 groups ``policy_kwargs``: ``manager_kwargs`` and ``worker_kwargs``.

Both are plain dicts for the user (settable from rl-zoo3 YAML, Optuna and ``sb3-hier train --hparam``), checked at
construction into the dataclasses below: an unknown key or a bad value raises an error naming ``manager_kwargs[key]``,
the value and what is allowed. The defaults are the library's recommendation; ``docs/algorithm.md`` says why each is
what it is, ``zoo_configs/table1/`` keeps the seed paper's Table 1 values.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from sb3_hier.common.her import check_her_kwargs
from sb3_hier.common.validation import (
    check_bool,
    check_ent_coef,
    check_float,
    check_fraction,
    check_index_list,
    check_int,
)

#: ``manager_kwargs["relabel"]`` values: HIRO's off-policy correction, HAC's hindsight action (False: none)
RELABEL_MODES = ("hiro", "hac")
#: ``worker_kwargs["hindsight_fraction"] = "auto"`` on a GoalEnv (the value measured on the U-maze, docs/benchmarks.md)
GOAL_ENV_HINDSIGHT_FRACTION = 0.5

SelfConfig = TypeVar("SelfConfig", bound="_LevelConfig")


class _LevelConfig:
    """``from_kwargs`` for a dataclass of one level's options."""

    #: the constructor argument the options come from (for messages)
    argument: str = ""

    @classmethod
    def from_kwargs(cls: type[SelfConfig], kwargs: dict[str, Any] | None) -> SelfConfig:
        """The options given in ``kwargs`` over the defaults, checked.

        :param kwargs: ``None`` or a dict of option names to values.
        """
        if kwargs is None:
            kwargs = {}
        if not isinstance(kwargs, dict):
            raise TypeError(f"{cls.argument}={kwargs!r}: must be a dict (or None), e.g. {cls.argument}=dict(gamma=0.95)")
        allowed = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
        unknown = sorted(set(kwargs) - set(allowed))
        if unknown:
            raise ValueError(f"{cls.argument}: unknown option(s) {unknown}; allowed: {allowed}")
        config = cls(**kwargs)
        config.check()
        return config

    def check(self) -> None:
        raise NotImplementedError

    def name(self, key: str) -> str:
        return f"{self.argument}[{key!r}]"


@dataclass
class ManagerConfig(_LevelConfig):
    """How the manager learns (``manager_kwargs``).

    :param learning_rate: its learning rate (Table 1: 1e-4; faster learns the mazes on 10⁴–10⁵ step budgets).
    :param buffer_size: manager transitions kept.
    :param batch_size: its minibatch size.
    :param gamma: discount per manager transition.
    :param tau: its Polyak coefficient.
    :param gradient_steps: manager gradient steps per training round of the worker (``1``: as often as the worker,
        i.e. c per manager transition); ``-1``: one per manager transition collected, as HIRO trains it.
    :param train_freq: with ``gradient_steps >= 1``, the manager trains at every ``train_freq``-th training round of
        the worker (``1``: every round); a value between 1 and c trades the manager's learning speed for cost.
    :param ent_coef: its entropy coefficient (a float, ``"auto"`` or ``"auto_<initial value>"``). Learned from 0.1
        because its reward is scaled by ``reward_scale`` = 0.1: α / scale then starts at SB3's default of 1.
    :param ent_coef_learning_rate: Adam learning rate of a learned α (``None``: the manager's ``learning_rate``). With
        one manager transition per c steps, α at the manager's rate barely moves.
    :param ent_coef_max: upper bound of a learned α (``None``: unbounded, as SB3). When the manager wants goals beyond
        the goal box its tanh saturates, log π grows, and an unbounded α can run away.
    :param target_entropy: target entropy of a learned α, in the manager's [-1, 1] goal units (``"auto"``: −goal_dim).
    :param reward_scale: the manager is paid ``reward_scale`` × the sum of env rewards over its segment (HIRO's 0.1:
        the sum over c = 10 steps is then on the scale of one env reward).
    :param sliding_windows: also train on c-step windows that start at every env step, not only at decisions (about
        c times more manager transitions from the same experience, each relabeled like any other).
    :param random_subgoal_steps: env steps during which sub-goals are drawn uniformly from the goal box while both
        levels already train, so the worker learns to reach goals everywhere first.
    :param relabel: how the sub-goal of a sampled manager transition is relabeled: ``"hiro"`` (HIRO's off-policy
        correction: the candidate goal under which the current worker most likely took the recorded actions; ``True``
        is the same), ``"hac"`` (HAC's hindsight action: the change the worker reached, s_{t+k}[dims] − s_t[dims]
        clipped to the goal range) or ``False`` (the goal the manager emitted).
    :param relabel_samples: Gaussian candidates around the achieved change (HIRO: 8, i.e. 10 candidates in all).
    :param relabel_threshold: relabel only when the stored goal's mean per-step log-likelihood of the recorded
        actions is below this (the seed paper's variant); ``None``: always take the argmax, as HIRO.
    :param her_kwargs: hindsight on the env goal of a GoalEnv (:mod:`~sb3_hier.common.her`): ``"auto"`` (on, with SB3
        ``HerReplayBuffer``'s defaults, when the env is a GoalEnv; off otherwise), ``None`` or ``False`` (off), or a
        dict of ``HerReplayBuffer``'s options ``n_sampled_goal`` (4), ``goal_selection_strategy`` (``"future"``,
        ``"final"`` or ``"episode"``) and ``copy_info_dict`` (False), which needs a GoalEnv.
    """

    argument = "manager_kwargs"

    learning_rate: float = 3e-4
    buffer_size: int = 200_000
    batch_size: int = 128
    gamma: float = 0.99
    tau: float = 0.005
    gradient_steps: int = 1
    train_freq: int = 1
    ent_coef: float | str = "auto_0.1"
    ent_coef_learning_rate: float | None = 3e-3
    ent_coef_max: float | None = None
    target_entropy: float | str = 0.0
    reward_scale: float = 0.1
    sliding_windows: bool = False
    random_subgoal_steps: int = 0
    relabel: bool | str = "hiro"
    relabel_samples: int = 8
    relabel_threshold: float | None = None
    her_kwargs: str | dict[str, Any] | None = "auto"

    def check(self) -> None:
        n = self.name
        if not callable(self.learning_rate):
            self.learning_rate = check_float(n("learning_rate"), self.learning_rate, minimum=0.0, strict=True)
        self.buffer_size = check_int(n("buffer_size"), self.buffer_size)
        self.batch_size = check_int(n("batch_size"), self.batch_size)
        self.gamma = check_float(n("gamma"), self.gamma, minimum=0.0, maximum=1.0)
        self.tau = check_float(n("tau"), self.tau, minimum=0.0, maximum=1.0)
        self.gradient_steps = check_int(
            n("gradient_steps"), self.gradient_steps, minimum=-1, meaning="-1: one per manager transition"
        )
        self.train_freq = check_int(n("train_freq"), self.train_freq)
        if self.train_freq > 1 and self.gradient_steps < 0:
            raise ValueError(
                f"{n('train_freq')}={self.train_freq} with {n('gradient_steps')}=-1: the manager already trains once per "
                "manager transition; drop one"
            )
        check_ent_coef(n("ent_coef"), self.ent_coef)
        if self.ent_coef_learning_rate is not None:
            self.ent_coef_learning_rate = check_float(
                n("ent_coef_learning_rate"), self.ent_coef_learning_rate, minimum=0.0, strict=True
            )
        if self.ent_coef_max is not None:
            self.ent_coef_max = check_float(n("ent_coef_max"), self.ent_coef_max, minimum=0.0, strict=True)
            learned, init_value = check_ent_coef(n("ent_coef"), self.ent_coef)
            bound, alpha = f"{n('ent_coef_max')}={self.ent_coef_max}", f"{n('ent_coef')}={self.ent_coef!r}"
            if not learned:
                raise ValueError(f"{bound} bounds a learned α, but {alpha} is fixed")
            if self.ent_coef_max < init_value:
                raise ValueError(f"{bound} is below the initial α {init_value} of {alpha}")
        if self.target_entropy != "auto":
            self.target_entropy = check_float(n("target_entropy"), self.target_entropy)
        self.reward_scale = check_float(n("reward_scale"), self.reward_scale)
        check_bool(n("sliding_windows"), self.sliding_windows)
        self.random_subgoal_steps = check_int(n("random_subgoal_steps"), self.random_subgoal_steps, minimum=0)
        self.relabel = check_relabel(n("relabel"), self.relabel)
        self.relabel_samples = check_int(n("relabel_samples"), self.relabel_samples, minimum=0)
        if self.relabel_threshold is not None:
            self.relabel_threshold = check_float(n("relabel_threshold"), self.relabel_threshold)
        self.her_kwargs = check_her_kwargs(self.her_kwargs)


def check_relabel(name: str, value: Any) -> str | bool:
    """``manager_kwargs["relabel"]``: ``"hiro"`` (or ``True``), ``"hac"`` or ``False``, returned as ``"hiro"``,
    ``"hac"`` or ``False``.

    :param name: the option's name (for the message).
    :param value: its value.
    """
    allowed = "'hiro' (or True: HIRO's off-policy correction), 'hac' (HAC's hindsight action) or False (none)"
    if isinstance(value, (bool, np.bool_)):
        return "hiro" if value else False
    if not isinstance(value, str):
        raise TypeError(f"{name}={value!r}: must be {allowed}")
    if value.lower() not in RELABEL_MODES:
        raise ValueError(f"{name}={value!r}: must be {allowed}")
    return value.lower()


@dataclass
class WorkerConfig(_LevelConfig):
    """What the worker is paid and how its goals are checked (``worker_kwargs``); its networks and SAC/DDPG options
    are the algorithm's own arguments (``learning_rate``, ``ent_coef``, …) as in SB3.

    :param intrinsic_reward_scale: the worker is paid ``intrinsic_reward_scale`` × −‖s + g − s'‖ (HIRO).
    :param env_reward_weight: fraction of the env reward added to the worker's reward (0: pure HIRO). A worker paid
        the env reward can solve a task on its own; check with ``sb3-hier evaluate`` whether the manager is used.
    :param hindsight_fraction: fraction of every worker minibatch replaced by hindsight transitions: a step of a
        stored segment relabeled with the change achieved at a later step of the same segment (HER's "future"
        restricted to the segment, as HAC's hindsight goal transitions), in [0, 1). ``"auto"``: 0.5 when the env is a
        GoalEnv (hindsight at both levels, with ``manager_kwargs["her_kwargs"]``), 0.0 otherwise; the algorithm
        replaces it by the number (:meth:`resolve_auto`).
    :param bootstraps_through_termination: the worker's TD target ignores the env's ``terminated`` (HIRO: its task,
        reach g, does not end with the env's episode); ``False`` cuts it there as flat SAC does.
    :param subgoal_tolerance: distance under which a sub-goal counts as reached in the logs
        (``rollout/subgoal_reached``); ``None``: 10 % of ‖goal_range‖.
    :param observation_dims: the (flat) observation entries the worker's networks see beside its sub-goal
        (``None``: all). A worker that sees only entries several envs share (the Panda tasks' robot entries 0–31)
        can be copied between their models with ``load_worker``; buffers keep the whole observation.
    :param trainable: ``False`` keeps the worker as it is (no worker gradient steps; the manager still learns), e.g.
        a worker copied from another model with ``load_worker``.
    """

    argument = "worker_kwargs"

    intrinsic_reward_scale: float = 1.0
    env_reward_weight: float = 0.0
    hindsight_fraction: float | str = "auto"
    bootstraps_through_termination: bool = True
    subgoal_tolerance: float | None = None
    observation_dims: list[int] | None = None
    trainable: bool = True

    def check(self) -> None:
        n = self.name
        if self.observation_dims is not None:
            self.observation_dims = check_index_list(n("observation_dims"), self.observation_dims)
        check_bool(n("trainable"), self.trainable)
        self.intrinsic_reward_scale = check_float(n("intrinsic_reward_scale"), self.intrinsic_reward_scale, minimum=0.0)
        self.env_reward_weight = check_float(n("env_reward_weight"), self.env_reward_weight)
        if not _is_auto(self.hindsight_fraction):
            self.hindsight_fraction = check_fraction(n("hindsight_fraction"), self.hindsight_fraction, also="'auto'")
        check_bool(n("bootstraps_through_termination"), self.bootstraps_through_termination)
        if self.subgoal_tolerance is not None:
            self.subgoal_tolerance = check_float(n("subgoal_tolerance"), self.subgoal_tolerance, minimum=0.0, strict=True)

    def resolve_auto(self, goal_env: bool) -> None:
        """Replace ``hindsight_fraction="auto"`` by its value for this env: 0.5 on a GoalEnv, else 0.0.

        :param goal_env: whether the env is a GoalEnv (:func:`~sb3_hier.common.her.detect_goal_env`).
        """
        if _is_auto(self.hindsight_fraction):
            self.hindsight_fraction = GOAL_ENV_HINDSIGHT_FRACTION if goal_env else 0.0


def _is_auto(value: Any) -> bool:
    return isinstance(value, str) and value == "auto"
