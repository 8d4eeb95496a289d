"""Evidence that the hierarchy is used: the same worker with the manager's sub-goals and with sub-goals that carry no
information (zeros, random goals, the episode's first goal frozen).

A worker that reaches the task's goal as often with zero or random sub-goals as with the manager's ignores the
manager: the model is a flat policy with an extra input. :func:`manager_ablation` runs the comparison on the same
seeded episodes; :func:`hierarchy_verdict` states what it shows::

    from sb3_hier.common.ablation import format_ablation, hierarchy_verdict, manager_ablation

    rows = manager_ablation(model, "sb3_hier/PointUMaze-v0", n_episodes=50)
    print(format_ablation(rows))
    print(hierarchy_verdict(rows).message)

Every mode acts through :meth:`HierarchicalPolicy.predict <sb3_hier.common.policies.HierarchicalPolicy.predict>`, so
the clock (a decision at the episode start and every ``manager_period`` steps) and the goal transition
g' = s + g − s' between decisions are the model's own. An ablation only replaces what ``predict`` asks the manager
for at a decision (:meth:`~sb3_hier.common.policies.HierarchicalPolicy.manager_goal`), for the duration of the call.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.vec_env import VecEnv

from sb3_hier.common.evaluation import seeded_torch
from sb3_hier.common.goals import goal_transition
from sb3_hier.common.policies import HierarchicalPolicy, HierarchyState

#: the modes of :func:`manager_ablation`, and what the worker is given at each manager decision
MODES: dict[str, str] = {
    "manager": "the manager's sub-goals (the full policy, as predict acts)",
    "zero": "a zero sub-goal: 'stay where you are'",
    "random": "a sub-goal drawn uniformly from the goal box (seeded)",
    "frozen": "the manager's first sub-goal of the episode, re-issued at every later decision",
    "held": "the manager's first target s + g kept for the whole episode: the manager never re-plans",
}
#: the modes :func:`manager_ablation` runs unless told otherwise (``"held"`` asks another question: does re-planning
#: matter, e.g. after a push; ``sb3-hier robustness --manager frozen`` runs it)
DEFAULT_MODES = ("manager", "zero", "random", "frozen")

#: the smallest drop in success rate, from the manager's sub-goals to the best ablation, that counts as "the
#: hierarchy is used". With 50 episodes per mode the standard error of a difference of two success rates is at most
#: sqrt(2 * 0.25 / 50) = 0.1, so 0.2 is about two standard errors (fewer episodes make it less than that).
VERDICT_THRESHOLD = 0.2

#: mixed into the seed of the "random" mode's goal generator, so that it is not the env's stream for the same seed
_RANDOM_GOALS_STREAM = 0x5B3

GoalFn = Callable[[th.Tensor, bool], th.Tensor]


def hierarchical_policy_of(model: Any) -> HierarchicalPolicy:
    """The :class:`~sb3_hier.common.policies.HierarchicalPolicy` of a model (or the policy itself).

    :param model: a HierarchicalSAC or HierarchicalDDPG, or its policy.
    :raises TypeError: for a flat model, which has no manager.
    """
    policy = model if isinstance(model, HierarchicalPolicy) else getattr(model, "policy", None)
    if not isinstance(policy, HierarchicalPolicy):
        raise TypeError(
            f"model: a {type(model).__name__} has no manager, so there are no sub-goals to ablate; manager_ablation "
            "needs a HierarchicalSAC or HierarchicalDDPG model"
        )
    return policy


def _check_modes(modes: Sequence[str]) -> tuple[str, ...]:
    if isinstance(modes, str):
        raise TypeError(f"modes={modes!r}: pass a sequence of mode names, e.g. ({modes!r},)")
    checked = tuple(modes)
    unknown = [m for m in checked if m not in MODES]
    if unknown or not checked:
        raise ValueError(f"modes={list(checked)!r}: expected a non-empty selection of {', '.join(MODES)}")
    if len(set(checked)) != len(checked):
        raise ValueError(f"modes={list(checked)!r}: every mode at most once")
    return checked


def _check_tolerance(model: Any, policy: HierarchicalPolicy, tolerance: float | None) -> float:
    if tolerance is None:
        own = getattr(model, "subgoal_tolerance", None)
        return float(own()) if callable(own) else policy.goal_box.default_tolerance()
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)):
        raise TypeError(f"tolerance={tolerance!r}: expected None (the model's subgoal_tolerance()) or a positive float")
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance={tolerance!r}: must be a finite distance > 0 in goal units")
    return float(tolerance)


class _AblatedGoals:
    """What ``predict`` gets instead of the manager's goals in one mode; :meth:`start_episode` before each episode.

    :param policy: the hierarchical policy.
    :param mode: ``"zero"``, ``"random"``, ``"frozen"`` or ``"held"``.
    :param manager_goal: the policy's own ``manager_goal`` (the frozen mode's first decision).
    :param seed: the seed of the first episode (the random mode's goals of episode k come from ``seed + k``).
    """

    def __init__(self, policy: HierarchicalPolicy, mode: str, manager_goal: GoalFn, seed: int) -> None:
        self.mode = mode
        self.manager_goal = manager_goal
        self.seed = seed
        self.half_range = policy.goal_box.half_range.astype(np.float32)
        self.dims = th.as_tensor(policy.goal_box.dims, dtype=th.long)
        self.rng = np.random.default_rng()
        self.frozen: th.Tensor | None = None
        #: the absolute target s_0[dims] + g_0 of the episode's first decision ("held")
        self.target: th.Tensor | None = None

    def start_episode(self, k: int) -> None:
        self.rng = np.random.default_rng([self.seed + k, _RANDOM_GOALS_STREAM])
        self.frozen = None
        self.target = None

    def __call__(self, obs: th.Tensor, deterministic: bool = False) -> th.Tensor:
        n, dim = obs.shape[0], self.half_range.shape[0]
        if self.mode == "zero":
            return th.zeros((n, dim), dtype=th.float32, device=obs.device)
        if self.mode == "random":
            goals = self.rng.uniform(-self.half_range, self.half_range, size=(n, dim)).astype(np.float32)
            return th.as_tensor(goals, device=obs.device)
        if self.mode == "held":  # the first decision's target, asked for again from wherever the state is now
            position = obs[:, self.dims.to(obs.device)]
            if self.target is None:
                self.target = (position + self.manager_goal(obs, deterministic)).detach().clone()
            return (self.target - position).detach()
        if self.frozen is None:  # "frozen": the episode's first decision is the manager's, every later one repeats it
            self.frozen = self.manager_goal(obs, deterministic).detach().clone()
        return self.frozen.expand(n, -1).clone()


@contextlib.contextmanager
def _manager_goals_replaced(policy: HierarchicalPolicy, goals: GoalFn | None) -> Iterator[None]:
    """Let ``policy.predict`` draw its sub-goals from ``goals`` inside the block (``None``: the manager's own)."""
    if goals is None:
        yield
        return
    attributes = vars(policy)  # an instance attribute (not a module or parameter), as nn.Module.__setattr__ stores it
    own = attributes.get("manager_goal")  # one already there (a test's spy) is put back
    attributes["manager_goal"] = goals
    try:
        yield
    finally:
        if own is None:
            del attributes["manager_goal"]
        else:
            attributes["manager_goal"] = own


class AblatedManager:
    """A model whose ``predict`` acts with the sub-goals of one ablation mode, for any evaluation loop that calls
    ``predict(obs, state, episode_start, deterministic)`` on one env (e.g.
    :func:`~sb3_hier.common.evaluation.evaluate_success`), so that the perturbed evaluations of ``sb3-hier
    robustness --manager frozen`` (mode ``"held"``) run the same code as :func:`manager_ablation`.

    An episode starts where ``state`` is ``None`` or ``episode_start`` is true. As in :func:`manager_ablation`, the
    ``"frozen"`` mode re-issues the episode's first decision of the manager at every later decision (between
    decisions the goal still follows g' = s + g − s' inside ``predict``), ``"held"`` keeps its target s_0 + g_0, and
    the ``"random"`` mode draws episode k's goals (k counted from 0 by this object) from a generator seeded with
    ``seed + k``. ``"manager"`` is the model as is.

    :param model: a HierarchicalSAC or HierarchicalDDPG (or its policy).
    :param mode: one of :data:`MODES`.
    :param seed: the seed of the first episode (only the ``"random"`` mode uses it).
    :raises TypeError: for a flat model.
    :raises ValueError: for an unknown mode.
    """

    def __init__(self, model: Any, mode: str, seed: int = 10_000) -> None:
        self.model = model
        self.policy = hierarchical_policy_of(model)
        (self.mode,) = _check_modes((mode,))
        self.goals = None if mode == "manager" else _AblatedGoals(self.policy, mode, self.policy.manager_goal, seed)
        self.episodes = 0

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
        **kwargs: Any,
    ) -> tuple[np.ndarray, Any]:
        """``model.predict`` with the manager's decisions replaced as the mode prescribes (same signature)."""
        starts = state is None or (episode_start is not None and bool(np.asarray(episode_start).any()))
        if starts and self.goals is not None:
            self.goals.start_episode(self.episodes)
            self.episodes += 1
        with _manager_goals_replaced(self.policy, self.goals):
            return self.model.predict(observation, state=state, episode_start=episode_start, deterministic=deterministic,
                                      **kwargs)  # fmt: skip


@dataclass
class _Windows:
    """Per c-step window: the change asked for at its decision and the change still asked for at its end."""

    asked: list[float]
    left: list[float]

    def close(self, policy: HierarchicalPolicy, state: HierarchyState, asked: float, end_obs: Any) -> None:
        # the goal still asked for at the window's end: the goal transition predict itself applies on the next step
        end = policy.flat_observation.flatten(end_obs).reshape(1, -1)[:, policy.goal_box.dims]
        left = goal_transition(state.previous_goal_obs, state.goal, end, np.arange(policy.goal_dim))
        self.asked.append(asked)
        self.left.append(float(np.linalg.norm(left[0])))


def _run_mode(
    policy: HierarchicalPolicy,
    env: gym.Env,
    mode: str,
    n_episodes: int,
    seed: int,
    deterministic: bool,
    tolerance: float,
) -> dict[str, Any]:
    goals = None if mode == "manager" else _AblatedGoals(policy, mode, policy.manager_goal, seed)
    successes, returns, lengths = [], [], []
    windows = _Windows([], [])
    with _manager_goals_replaced(policy, goals):
        for k in range(n_episodes):
            if goals is not None:
                goals.start_episode(k)
            with seeded_torch(None if deterministic else seed + k, policy.device):
                obs, _ = env.reset(seed=seed + k)
                state: HierarchyState | None = None
                start = np.array([True])
                done, total, success, steps, asked = False, 0.0, False, 0, 0.0
                while not done:
                    previous = state
                    action, state = policy.predict(obs, state=state, episode_start=start, deterministic=deterministic)
                    if int(state.steps_since_decision[0]) == 1:  # the manager (or the ablation) decided at this step
                        if previous is not None:
                            windows.close(policy, previous, asked, obs)
                        asked = float(np.linalg.norm(state.goal[0]))
                    obs, reward, terminated, truncated, info = env.step(action)
                    start = np.array([False])
                    total += float(reward)
                    steps += 1
                    success = success or bool(info.get("is_success", False))
                    done = bool(terminated or truncated)
                assert state is not None
                windows.close(policy, state, asked, obs)  # the episode's last window, however short
            successes.append(success)
            returns.append(total)
            lengths.append(steps)
    asked_arr, left_arr = np.asarray(windows.asked), np.asarray(windows.left)
    meaningful = asked_arr > tolerance  # as rollout/subgoal_remaining: (almost) zero goals ask for nothing to measure
    return {
        "mode": mode,
        "success_rate": float(np.mean(successes)),
        "mean_return": float(np.mean(returns)),
        "mean_length": float(np.mean(lengths)),
        "subgoal_attainment": float(np.mean(left_arr <= tolerance)),
        "subgoal_remaining": float(np.mean(left_arr[meaningful] / asked_arr[meaningful])) if meaningful.any() else math.nan,
        "windows": int(left_arr.size),
        "tolerance": tolerance,
        "episodes": n_episodes,
        "deterministic": deterministic,
    }


def manager_ablation(
    model: Any,
    env: str | gym.Env,
    n_episodes: int = 50,
    seed: int = 10_000,
    deterministic: bool = True,
    modes: Sequence[str] = DEFAULT_MODES,
    tolerance: float | None = None,
) -> list[dict[str, Any]]:
    """Success, return and sub-goal attainment of the same worker under the manager's and under ablated sub-goals.

    The modes (:data:`MODES`) change only the goal the worker receives at a manager decision (at the episode start
    and every ``manager_period`` steps, the model's clock); between decisions the goal follows g' = s + g − s'
    as in ``predict``:

    * ``"manager"``: the manager's sub-goals, i.e. the full policy (the numbers of
      :func:`~sb3_hier.common.evaluation.evaluate_success` on the same episodes);
    * ``"zero"``: a zero relative goal, "stay where you are";
    * ``"random"``: goals drawn uniformly from the goal box, episode k's from a generator seeded with ``seed + k``;
    * ``"frozen"``: the manager decides at the episode start only; every later decision re-issues that relative goal
      (the same change asked for every c steps);
    * ``"held"`` (not run by default): the manager decides at the episode start only and the worker keeps pursuing
      that absolute target s_0 + g_0 to the end, as if the manager never acted again.

    A window is the c steps (fewer at the episode's end) from one decision to the next. Sub-goal attainment is the
    share of windows whose end state is within ``tolerance`` of the target, i.e. ‖g'‖ ≤ ε for the goal g' still asked
    for at the window's end; ``subgoal_remaining`` is the mean of ‖g_end‖ / ‖g_start‖ over windows that asked for more
    than ε (0: reached, 1: no progress, > 1: moved away; NaN when no window did, as in ``"zero"``), the evaluation
    twins of the training logs ``rollout/subgoal_reached`` and ``rollout/subgoal_remaining``.

    Episode k of every mode is ``env.reset(seed=seed + k)``; an episode succeeds when ``info["is_success"]`` is true at
    any step. With ``deterministic=False`` torch's sampling is seeded with ``seed + k`` per episode (the global
    generator is restored), so the stochastic numbers are reproducible too.

    :param model: a HierarchicalSAC or HierarchicalDDPG (or its policy).
    :param env: a registered env id or a (non-vectorized) env instance, not closed when given as an instance.
    :param n_episodes: episodes per mode (>= 1).
    :param seed: seed of the first episode.
    :param deterministic: deterministic worker and manager actions.
    :param modes: which of :data:`MODES` to run, in this order.
    :param tolerance: ε in goal units; ``None``: the model's ``subgoal_tolerance()`` (``worker_kwargs`` or 10 % of
        ‖goal_range‖).
    :return: one row per mode: ``mode``, ``success_rate``, ``mean_return``, ``mean_length``, ``subgoal_attainment``,
        ``subgoal_remaining``, ``windows``, ``tolerance``, ``episodes``, ``deterministic``.
    :raises TypeError: for a flat model, a VecEnv or malformed arguments.
    :raises ValueError: for ``n_episodes < 1``, an unknown mode or a non-positive tolerance.
    """
    policy = hierarchical_policy_of(model)
    if isinstance(n_episodes, bool) or not isinstance(n_episodes, (int, np.integer)):
        raise TypeError(f"n_episodes={n_episodes!r}: expected an int >= 1")
    if n_episodes < 1:
        raise ValueError(f"n_episodes={n_episodes}: must be >= 1")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed={seed!r}: expected an int (episode k is reset with seed + k)")
    if isinstance(env, VecEnv):
        raise TypeError("env: a VecEnv is not supported; pass one gymnasium env (or its id), episodes run one at a time")
    checked_modes = _check_modes(modes)
    eps = _check_tolerance(model, policy, tolerance)
    own_env = isinstance(env, str)
    eval_env = gym.make(env) if isinstance(env, str) else env
    try:
        return [
            _run_mode(policy, eval_env, mode, int(n_episodes), int(seed), bool(deterministic), eps) for mode in checked_modes
        ]
    finally:
        if own_env:
            eval_env.close()


@dataclass(frozen=True)
class HierarchyVerdict:
    """What a :func:`manager_ablation` shows about the hierarchy.

    :param used: the manager's sub-goals raise success by at least ``threshold`` over every ablation.
    :param conclusive: ``used``, or an ablation succeeds in at least ``threshold`` of the episodes (the worker
        succeeds without the manager); ``False`` when nothing succeeds often enough to compare.
    :param margin: success with the manager's sub-goals minus that of the best ablation.
    :param manager_success: success rate of the ``"manager"`` row.
    :param best_ablation: the ablation mode with the highest success rate.
    :param best_ablation_success: its success rate.
    :param threshold: the margin that counts (:data:`VERDICT_THRESHOLD`).
    :param message: one sentence to print.
    """

    used: bool
    conclusive: bool
    margin: float
    manager_success: float
    best_ablation: str
    best_ablation_success: float
    threshold: float
    message: str


def hierarchy_verdict(rows: Sequence[dict[str, Any]], threshold: float = VERDICT_THRESHOLD) -> HierarchyVerdict:
    """Whether the worker uses the manager's sub-goals, from the rows of :func:`manager_ablation`.

    ``used = success(manager) − max(success of the ablations) >= threshold`` (zero, random, frozen; a ``"held"`` row
    is not an ablation of the goals). Otherwise the worker succeeds without
    the manager ("not hierarchical") when an ablation succeeds in at least ``threshold`` of the episodes, and the
    comparison is inconclusive when nothing does (train longer or evaluate more episodes).

    :param rows: rows with ``mode`` and ``success_rate``: a ``"manager"`` row and at least one ablation.
    :param threshold: the drop in success rate that counts, in (0, 1] (default :data:`VERDICT_THRESHOLD`: about two
        standard errors at 50 episodes per mode).
    :raises ValueError: without a ``"manager"`` row or an ablation row, or for a threshold outside (0, 1].
    """
    if not 0 < threshold <= 1:
        raise ValueError(f"threshold={threshold!r}: must lie in (0, 1] (a difference of success rates)")
    success = {str(r["mode"]): float(r["success_rate"]) for r in rows}
    # "held" keeps the manager's own first target: it asks whether re-planning matters, not whether the goals do
    ablations = {m: s for m, s in success.items() if m not in ("manager", "held")}
    if "manager" not in success or not ablations:
        raise ValueError(
            f"rows of modes {list(success)}: the verdict needs the 'manager' row and at least one of zero, random, frozen"
        )
    best = max(ablations, key=lambda m: ablations[m])
    s_manager, s_best = success["manager"], ablations[best]
    margin = s_manager - s_best
    used = margin >= threshold - 1e-12  # success rates are multiples of 1/episodes: no float noise at the boundary
    if used:
        message = (
            f"the worker needs the manager's sub-goals: success {s_manager:.2f} with them, at most {s_best:.2f} without "
            f"({best}), a drop of {margin:.2f} >= {threshold:.2f}: hierarchical"
        )
    elif s_best >= threshold:
        message = (
            f"the worker succeeds without the manager: success {s_best:.2f} with {best} sub-goals against {s_manager:.2f} "
            f"with the manager's (drop {margin:.2f} < {threshold:.2f}): not hierarchical"
        )
    else:
        message = (
            f"inconclusive: success {s_manager:.2f} with the manager's sub-goals and at most {s_best:.2f} without "
            f"({best}), both below {threshold:.2f}; train longer or evaluate more episodes"
        )
    conclusive = used or s_best >= threshold
    return HierarchyVerdict(used, conclusive, margin, s_manager, best, s_best, threshold, message)


def format_ablation(rows: Sequence[dict[str, Any]]) -> str:
    """A small text table of :func:`manager_ablation` rows (attainment at ε = the rows' tolerance)."""
    lines = [f"{'mode':<8}  {'success':>7}  {'return':>9}  {'attained':>8}  {'remaining':>9}  {'eps':>7}  {'episodes':>8}"]
    for r in rows:
        remaining = "-" if math.isnan(r["subgoal_remaining"]) else f"{r['subgoal_remaining']:.2f}"
        lines.append(
            f"{r['mode']:<8}  {r['success_rate']:>7.2f}  {r['mean_return']:>9.2f}  {r['subgoal_attainment']:>8.2f}  "
            f"{remaining:>9}  {r['tolerance']:>7.3g}  {r['episodes']:>8d}"
        )
    return "\n".join(lines)


__all__ = [
    "DEFAULT_MODES",
    "MODES",
    "AblatedManager",
    "VERDICT_THRESHOLD",
    "HierarchyVerdict",
    "format_ablation",
    "hierarchical_policy_of",
    "hierarchy_verdict",
    "manager_ablation",
]
