"""``sb3-hier plot-subgoals``: one (or a few) seeded evaluation episodes of a hierarchical model, drawn with its sub-goals.

:func:`record_episode` runs the episode and returns plain arrays: the goal-dim positions at every step, the steps at
which the manager acted, the relative goal it emitted and the absolute target ``s + g`` it stands for.
:func:`plot_subgoal_episodes` draws them (matplotlib, Agg): the trajectory of the first two goal dims coloured by
time, start and end, the env's goal, one arrow per sub-goal from where the manager acted to its target, and the
maze walls when the env has them (:func:`maze_walls`: sb3_hier's ``PointMazeEnv`` and gymnasium-robotics'
PointMaze/AntMaze). :func:`plot_subgoals` is the verb: load a run folder or zip, record, plot.

How sub-goals are read: ``model.predict`` returns the hierarchy's ``state`` = (goal-dim observation, relative goal,
steps since the manager acted); the manager acted at this step exactly when the step counter is 1 after the call,
and ``policy.subgoal_from_state(state)`` gives the relative goal g and the target s + g. Between decisions the goal
follows g' = s + g − s' (HIRO eq. 2), which keeps the target fixed: the per-step ``held_targets`` (drawn with
``drift=True``) show that it stays put while the worker moves towards it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from sb3_hier.common.evaluation import seeded_torch
from sb3_hier.common.extras import require
from sb3_hier.common.policies import HierarchicalPolicy
from sb3_hier.envs.phases import phase_names, task_phase
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.common import make_env

#: ``--mode`` -> (worker deterministic, manager deterministic)
MODES: dict[str, tuple[bool, bool]] = {
    "deterministic": (True, True),
    "stochastic-manager": (True, False),
    "stochastic": (False, False),
}

#: the algorithms of :data:`sb3_hier.experiments.config.ALGOS` that have a manager
HIERARCHICAL_ALGOS = ("hddpg", "hsac")

#: a wall cell as ``(x_min, y_min, width, height)`` in the goal dims' (world) units
Rectangle = tuple[float, float, float, float]

DEFAULT_FILE = "subgoals.png"
#: ``--view``: the plane of the first two goal dims, every goal dim against time, or the one that fits the env
VIEWS = ("auto", "plane", "timeline")


@dataclass
class SubgoalEpisode:
    """One recorded episode (``T`` steps, ``M`` manager decisions, ``k`` goal dims); every array is plain numpy.

    :param positions: goal dims of the observation at steps ``0 … T`` (the last one is the final observation),
        ``(T + 1, k)``.
    :param decision_steps: the steps at which the manager emitted a sub-goal, ``(M,)``.
    :param relative: the relative sub-goal g emitted at each decision, ``(M, k)``.
    :param targets: the absolute target s + g of each decision (position at the decision + g), ``(M, k)``.
    :param held_targets: the target held at each step (s_t + g_t after the goal transition), ``(T, k)``.
    :param actions: the actions taken, ``(T, action_dim)``.
    :param rewards: the env rewards, ``(T,)``.
    :param success: whether ``info["is_success"]`` was true at any step.
    :param goal: the env's goal in goal-dim units (``env.unwrapped.goal``) or None.
    :param seed: the episode's reset seed.
    :param mode: one of :data:`MODES`.
    :param manager_period: the model's c.
    :param goal_dims: the observation indices of the goal dims.
    :param phases: for Panda envs, the task phase at steps ``0 … T`` as indices into ``phase_names``
        (:func:`sb3_hier.envs.phases.task_phase`), ``(T + 1,)``; None for other envs.
    :param phase_names: the task's phases, in order (empty for other envs).
    """

    positions: np.ndarray
    decision_steps: np.ndarray
    relative: np.ndarray
    targets: np.ndarray
    held_targets: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    success: bool
    goal: np.ndarray | None
    seed: int
    mode: str
    manager_period: int
    goal_dims: np.ndarray
    phases: np.ndarray | None = None
    phase_names: tuple[str, ...] = ()

    @property
    def length(self) -> int:
        """Steps taken."""
        return int(self.rewards.shape[0])

    @property
    def episode_return(self) -> float:
        """Sum of the env rewards."""
        return float(self.rewards.sum())

    def subgoal_errors(self) -> np.ndarray:
        """Per decision, the distance left to its target when the next decision (or the episode's end) came, ``(M,)``."""
        ends = np.append(self.decision_steps[1:], self.length)
        return np.linalg.norm(self.positions[ends] - self.targets, axis=-1)

    def summary(self) -> dict[str, Any]:
        """Seed, success, steps, return, decisions and the mean of :meth:`subgoal_errors`, JSON-ready."""
        errors = self.subgoal_errors()
        return {
            "seed": self.seed,
            "mode": self.mode,
            "success": self.success,
            "steps": self.length,
            "return": round(self.episode_return, 3),
            "decisions": int(self.decision_steps.size),
            "mean_subgoal_error": round(float(errors.mean()), 4) if errors.size else None,
        }


def check_mode(mode: str) -> tuple[bool, bool]:
    """``(worker deterministic, manager deterministic)`` of a ``--mode``.

    :param mode: one of :data:`MODES`.
    :raises ValueError: on anything else.
    """
    if mode not in MODES:
        raise ValueError(f"mode={mode!r}: expected one of {', '.join(MODES)}")
    return MODES[mode]


def hierarchical_policy(model: Any) -> HierarchicalPolicy:
    """The :class:`~sb3_hier.common.policies.HierarchicalPolicy` of a model.

    :param model: a HierarchicalSAC or HierarchicalDDPG.
    :raises TypeError: for a flat model (no manager, no sub-goals).
    """
    policy = getattr(model, "policy", None)
    if not isinstance(policy, HierarchicalPolicy):
        raise TypeError(f"model: a {type(model).__name__} has no manager; sub-goals need a hierarchical model (hsac or hddpg)")
    return policy


def env_goal(env: gym.Env) -> np.ndarray | None:
    """The env's goal (``env.unwrapped.goal``) as a float array, or None when it has none.

    sb3_hier's point mass and mazes and gymnasium-robotics' mazes have one, in the units of their (x, y) goal dims.

    :param env: the env (after ``reset``: some goals change per episode).
    """
    goal = getattr(env.unwrapped, "goal", None)
    if goal is None:
        return None
    try:
        arr = np.asarray(goal, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        return None
    return arr.copy() if arr.size >= 2 else None


def maze_walls(env: gym.Env) -> list[Rectangle] | None:
    """The wall cells of a maze env as ``(x_min, y_min, width, height)`` rectangles, or None when it has no maze.

    Reads sb3_hier's :meth:`~sb3_hier.envs.maze.PointMazeEnv.wall_rectangles`, or gymnasium-robotics' ``maze``
    (PointMaze/AntMaze: cells equal to 1 in ``maze_map`` are walls, centred at ``cell_rowcol_to_xy``, of side
    ``maze_size_scaling``).

    :param env: the env (any wrappers).
    """
    unwrapped = env.unwrapped
    rectangles = getattr(unwrapped, "wall_rectangles", None)
    if callable(rectangles):
        return [(float(x), float(y), float(w), float(h)) for x, y, w, h in rectangles()]
    maze = getattr(unwrapped, "maze", None)
    if maze is None or not all(hasattr(maze, a) for a in ("maze_map", "maze_size_scaling", "cell_rowcol_to_xy")):
        return None
    side = float(maze.maze_size_scaling)
    walls = []
    for i, row in enumerate(maze.maze_map):
        for j, cell in enumerate(row):
            if isinstance(cell, (int, np.integer)) and not isinstance(cell, bool) and cell == 1:
                x, y = np.asarray(maze.cell_rowcol_to_xy(np.array([i, j])), dtype=np.float64)
                walls.append((float(x - side / 2), float(y - side / 2), side, side))
    return walls


def _goal_position(model: Any, obs: Any, state: Any) -> np.ndarray:
    # the goal dims of an observation, read the way predict reads them (its first state entry); the action is unused
    _, new_state = model.predict(obs, state=state, episode_start=np.array([False]), deterministic=True,
                                 manager_deterministic=True)  # fmt: skip
    return np.asarray(new_state[0][0], dtype=np.float32).copy()


def record_episode(model: Any, env: gym.Env, seed: int = 10_000, mode: str = "deterministic") -> SubgoalEpisode:
    """Run one seeded episode and record the trajectory of the goal dims and every sub-goal the manager emitted.

    The manager acted at step t when the state's step counter is 1 after ``predict`` on the observation of step t;
    ``policy.subgoal_from_state`` then gives the emitted g and its target s_t + g. Sampling (``mode`` other than
    ``"deterministic"``) draws from torch's generator seeded with ``seed`` for the episode, which leaves the global
    generator as it was.

    :param model: a HierarchicalSAC or HierarchicalDDPG.
    :param env: an env instance (reset with ``seed``; not closed).
    :param seed: the reset seed (and torch's sampling seed).
    :param mode: ``"deterministic"`` (both levels), ``"stochastic-manager"`` (sampled sub-goals, deterministic
        worker) or ``"stochastic"`` (both sample).
    :return: the arrays of :class:`SubgoalEpisode`.
    :raises ValueError: on an unknown mode.
    :raises TypeError: for a model without a manager.
    """
    worker_det, manager_det = check_mode(mode)
    policy = hierarchical_policy(model)
    positions, decisions, relative, targets, held, actions, rewards = [], [], [], [], [], [], []
    names = _phase_names(env)
    phases: list[int] = []
    with seeded_torch(seed, policy.device):
        obs, _ = env.reset(seed=seed)
        goal = env_goal(env)
        if names:
            phases.append(task_phase(env))
        state, start = None, np.array([True])
        done, success, t = False, False, 0
        while not done:
            action, state = model.predict(obs, state=state, episode_start=start, deterministic=worker_det,
                                          manager_deterministic=manager_det)  # fmt: skip
            sub = policy.subgoal_from_state(state)
            positions.append(np.asarray(state[0][0], dtype=np.float32).copy())
            if int(state[2][0]) == 1:
                decisions.append(t)
                relative.append(sub["relative"][0])
                targets.append(sub["target"][0])
            held.append(sub["target"][0])
            actions.append(np.asarray(action, dtype=np.float32).copy())
            obs, reward, terminated, truncated, info = env.step(action)
            start = np.array([False])
            rewards.append(float(reward))
            if names:
                phases.append(task_phase(env))
            success = success or bool(info.get("is_success", False))
            done = bool(terminated or truncated)
            t += 1
        positions.append(_goal_position(model, obs, state))
    k = policy.goal_dim
    return SubgoalEpisode(
        positions=np.stack(positions),
        decision_steps=np.asarray(decisions, dtype=np.int64),
        relative=np.asarray(relative, dtype=np.float32).reshape(-1, k),
        targets=np.asarray(targets, dtype=np.float32).reshape(-1, k),
        held_targets=np.asarray(held, dtype=np.float32).reshape(-1, k),
        actions=np.stack(actions),
        rewards=np.asarray(rewards, dtype=np.float64),
        success=success,
        goal=goal,
        seed=int(seed),
        mode=mode,
        manager_period=policy.manager_period,
        goal_dims=policy.goal_box.dims.copy(),
        phases=np.asarray(phases, dtype=np.int64) if names else None,
        phase_names=names,
    )


def _phase_names(env: gym.Env) -> tuple[str, ...]:
    """The task phases of a Panda env (:data:`sb3_hier.envs.phases.PHASES`); empty for any other env."""
    try:
        return phase_names(env)
    except TypeError:
        return ()


def record_episodes(
    model: Any, env: gym.Env, episodes: int = 1, seed: int = 10_000, mode: str = "deterministic"
) -> list[SubgoalEpisode]:
    """:func:`record_episode` for seeds ``seed, seed + 1, …`` (the episodes ``sb3-hier evaluate`` runs first).

    :param model: a HierarchicalSAC or HierarchicalDDPG.
    :param env: an env instance (not closed).
    :param episodes: how many (>= 1).
    :param seed: seed of the first episode.
    :param mode: one of :data:`MODES`.
    :raises ValueError: when ``episodes < 1`` or on an unknown mode.
    """
    if episodes < 1:
        raise ValueError(f"episodes={episodes}: must be >= 1")
    return [record_episode(model, env, seed + k, mode) for k in range(episodes)]


def _pyplot() -> Any:
    with require("plots", feature="sb3-hier plot-subgoals"):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

    return plt


def goal_dim_labels(env: gym.Env | None, goal_dims: np.ndarray) -> list[str]:
    """One axis label per goal dim: ``"<name> (obs[d])"`` from the env's ``goal_spec`` where it names them, else
    ``"obs[d]"``.

    :param env: the env (or None: indices only).
    :param goal_dims: observation indices of the goal dims.
    """
    spec = getattr(env.unwrapped, "goal_spec", None) if env is not None else None
    names = list(getattr(spec, "names", None) or [])
    dims = [int(d) for d in getattr(spec, "dims", ())]
    labels = []
    for d in goal_dims:
        name = names[dims.index(int(d))] if int(d) in dims and len(names) == len(dims) else None
        labels.append(f"{name} (obs[{int(d)}])" if name else f"obs[{int(d)}]")
    return labels


def save_figure(fig: Any, path: str | Path) -> Path:
    """Write ``fig`` as a PNG at ``path`` (parents created) and close it."""
    plt = _pyplot()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _draw_episode(ax: Any, ep: SubgoalEpisode, walls: Sequence[Rectangle] | None, drift: bool, cmap: Any, norm: Any) -> None:
    from matplotlib import patheffects
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Rectangle as Patch

    xy = ep.positions[:, :2].astype(np.float64)
    points: list[np.ndarray] = [xy]
    if walls:
        for x, y, w, h in walls:
            ax.add_patch(Patch((x, y), w, h, facecolor="0.6", edgecolor="0.45", linewidth=0.5, zorder=0))
        points.append(np.array([(x, y) for x, y, _, _ in walls] + [(x + w, y + h) for x, y, w, h in walls]))
    # the trajectory, coloured by step, with a white outline so that it stands out from the sub-goal arrows
    line = LineCollection(list(np.stack([xy[:-1], xy[1:]], axis=1)), cmap=cmap, norm=norm, linewidths=2.4, zorder=3,
                          label="trajectory (colour: step)")  # fmt: skip
    line.set_array(np.arange(len(xy) - 1, dtype=float))
    line.set_path_effects([patheffects.Stroke(linewidth=4.4, foreground="white"), patheffects.Normal()])
    ax.add_collection(line)
    if ep.decision_steps.size:
        starts = xy[ep.decision_steps]
        ends = ep.targets[:, :2].astype(np.float64)
        colors = cmap(norm(ep.decision_steps.astype(float)))
        ax.quiver(starts[:, 0], starts[:, 1], ends[:, 0] - starts[:, 0], ends[:, 1] - starts[:, 1], color=colors,
                  angles="xy", scale_units="xy", scale=1.0, width=0.003, headwidth=5, headlength=6, alpha=0.75,
                  zorder=4)  # fmt: skip
        ax.scatter(ends[:, 0], ends[:, 1], c=colors, s=32, marker="o", edgecolors="black", linewidths=0.6, zorder=5,
                   label=f"sub-goal: arrow s → s + g, every {ep.manager_period} steps")  # fmt: skip
        points.append(ends)
    if drift and ep.held_targets.size:
        # the target held at each step, one trail per decision (a gap at each decision): a dot if it stays put
        trail = ep.held_targets[:, :2].astype(np.float64)
        breaks = np.insert(trail, ep.decision_steps[1:], np.nan, axis=0)
        ax.plot(*breaks.T, color="tab:red", linewidth=1.0, marker=".", markersize=3, alpha=0.8, zorder=6,
                label="target held per step")  # fmt: skip
    ax.scatter(*xy[0], s=90, marker="o", facecolor="white", edgecolors="black", linewidths=1.5, zorder=7, label="start")
    ax.scatter(*xy[-1], s=110, marker="X", color="black", edgecolors="white", linewidths=0.8, zorder=7, label="end")
    if ep.goal is not None:
        ax.scatter(*ep.goal[:2], s=260, marker="*", color="gold", edgecolors="black", linewidths=0.8, zorder=6,
                   label="env goal")  # fmt: skip
        points.append(ep.goal[None, :2])
    every_point = np.concatenate(points)
    lo, hi = every_point.min(axis=0), every_point.max(axis=0)
    span = max(float((hi - lo).max()), 1e-6)
    ax.set_xlim(lo[0] - 0.04 * span, hi[0] + 0.04 * span)
    ax.set_ylim(lo[1] - 0.04 * span, hi[1] + 0.04 * span)
    if ep.decision_steps.size:
        # number the decisions 0, 1, ...; skip a number whose target sits on one already numbered (a stuck manager)
        numbered: list[np.ndarray] = []
        for k, end in enumerate(ep.targets[:, :2].astype(np.float64)):
            if all(np.hypot(*(end - q)) > 0.035 * span for q in numbered):
                ax.annotate(str(k), end, xytext=(3, 3), textcoords="offset points", fontsize=7, zorder=6)
                numbered.append(end)
    ax.set_aspect("equal")
    ax.grid(alpha=0.25, zorder=-1)


def _episode_line(ep: SubgoalEpisode) -> str:
    outcome = "success" if ep.success else "no success"
    return f"seed {ep.seed}: {outcome}, {ep.length} steps, return {ep.episode_return:.2f}, {ep.decision_steps.size} sub-goals"


def plot_subgoal_episodes(
    episodes: Sequence[SubgoalEpisode],
    path: str | Path,
    env_id: str | None = None,
    walls: Sequence[Rectangle] | None = None,
    env: gym.Env | None = None,
    drift: bool = False,
    title: str | None = None,
) -> Path:
    """Draw recorded episodes, one panel each, as a PNG.

    Each panel: the trajectory of the first two goal dims coloured by step (start: open circle, end: cross), the
    env's goal (star), an arrow per sub-goal from where the manager acted to its target s + g, coloured by the step
    of the decision and numbered 0, 1, … (a number is left out where its target sits on one already numbered), the
    walls in grey.

    :param episodes: from :func:`record_episodes`.
    :param path: the PNG file.
    :param env_id: named in the title.
    :param walls: wall rectangles (:func:`maze_walls`).
    :param env: the env, only to name the axes from its ``goal_spec``.
    :param drift: also draw the target held at every step (it stays on s + g under the goal transition).
    :param title: replaces the first title line (default: the env id, the mode and c).
    :raises ValueError: when there are no episodes or fewer than two goal dims.
    """
    if not episodes:
        raise ValueError("episodes: need at least one recorded episode")
    if episodes[0].positions.shape[1] < 2:
        raise ValueError(f"goal_dims={episodes[0].goal_dims.tolist()}: the picture needs at least two goal dims (x, y)")
    plt = _pyplot()
    from matplotlib.colors import Normalize  # _pyplot checked the [plots] extra

    n = len(episodes)
    cols = n if n <= 3 else int(np.ceil(np.sqrt(n)))
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(6.0 * cols + 1.0, 5.6 * rows + 0.6), squeeze=False, layout="constrained")
    cmap = plt.get_cmap("viridis")
    norm = Normalize(0, max(ep.length for ep in episodes))
    xlabel, ylabel = goal_dim_labels(env, episodes[0].goal_dims[:2])
    ep0 = episodes[0]
    head = title or f"{env_id or 'env'} · {ep0.mode} · sub-goals every c = {ep0.manager_period} steps"
    for i, ax in enumerate(axes.flat):
        if i >= n:
            ax.set_visible(False)
            continue
        _draw_episode(ax, episodes[i], walls, drift, cmap, norm)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        if n > 1:
            ax.set_title(_episode_line(episodes[i]), fontsize=10)
    if n == 1:
        axes[0, 0].set_title(f"{head}\n{_episode_line(ep0)}", fontsize=10)
    else:
        fig.suptitle(head)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=8, loc="outside lower center", ncol=3 if n == 1 else len(labels), frameon=False)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=norm)
    fig.colorbar(sm, ax=[a for a in axes.flat if a.get_visible()], shrink=0.8, label="step")
    return save_figure(fig, path)


def plot_subgoals(
    path: str | Path,
    out: str | Path | None = None,
    env: str | None = None,
    algo: str | None = None,
    episodes: int = 1,
    seed: int = 10_000,
    mode: str = "deterministic",
    env_kwargs: dict[str, Any] | None = None,
    drift: bool = False,
    title: str | None = None,
    model: Any = None,
    view: str = "auto",
) -> dict[str, Any]:
    """Load a model, record seeded evaluation episodes on its env and write the sub-goal picture.

    :param path: run folder or model zip (found and loaded as ``sb3-hier evaluate`` does).
    :param out: the PNG (default: ``subgoals.png`` in the run folder, or next to the zip).
    :param env: env id (default: the run's).
    :param algo: ``hsac`` or ``hddpg`` (needed for a zip outside a run folder).
    :param episodes: episodes (seeds ``seed, seed + 1, …``), one panel each.
    :param seed: seed of the first episode.
    :param mode: ``deterministic``, ``stochastic-manager`` or ``stochastic``.
    :param env_kwargs: env kwargs merged over the run's.
    :param drift: also draw the target held at every step.
    :param title: first title line (default: env id, mode, c).
    :param model: an already loaded model (skips loading).
    :param view: ``"plane"`` (the first two goal dims as a map, :func:`plot_subgoal_episodes`), ``"timeline"`` (every
        goal dim against time over the task's phases, :func:`~sb3_hier.experiments.subgoal_timeline.plot_subgoal_timeline`)
        or ``"auto"``: the timeline on Panda envs and for a single goal dim, the plane otherwise.
    :return: ``png`` (the file), ``episodes`` (:class:`SubgoalEpisode` list) and ``summary`` (one dict each).
    :raises ConfigError: on an unknown env id, a flat or unknown algorithm (sac, ddpg), or when the env is unknown
        for a bare zip.
    :raises ValueError: on ``episodes < 1``, an unknown mode or view.
    :raises TypeError: for a flat ``model`` passed in.
    """
    from sb3_hier.experiments.evaluate import load_model, run_info
    from sb3_hier.experiments.subgoal_timeline import plot_subgoal_timeline

    if episodes < 1:
        raise ValueError(f"--episodes {episodes}: must be >= 1")
    if view not in VIEWS:
        raise ValueError(f"--view {view!r}: expected one of {', '.join(VIEWS)}")
    check_mode(mode)
    if model is None:
        name = algo or run_info(path)["algo"]
        if name is not None and name not in HIERARCHICAL_ALGOS:
            valid = ", ".join(HIERARCHICAL_ALGOS)
            raise cfg.ConfigError(f"--algo {name!r}: sub-goals need a hierarchical model; valid: {valid}")
        model, info = load_model(path, algo)
    else:
        info = run_info(path)
    hierarchical_policy(model)
    env_id = env or info["env"]
    if env_id is None:
        ids = ", ".join(cfg.registered_env_ids())
        raise cfg.ConfigError(f"{str(path)!r} is not in a run folder: pass --env (one of {ids})")
    cfg.check_env_id(env_id)
    target = Path(out) if out is not None else Path(info["model"]).parent / DEFAULT_FILE
    e = make_env(env_id, {**info["env_kwargs"], **(env_kwargs or {})})
    try:
        recorded = record_episodes(model, e, episodes, seed, mode)
        if view == "auto":
            view = "timeline" if recorded[0].phases is not None or recorded[0].positions.shape[1] < 2 else "plane"
        if view == "timeline":
            png = plot_subgoal_timeline(recorded, target, env_id, e, title)
        else:
            png = plot_subgoal_episodes(recorded, target, env_id, maze_walls(e), e, drift, title)
    finally:
        e.close()
    return {"png": png, "episodes": recorded, "summary": [ep.summary() for ep in recorded]}


__all__ = [
    "HIERARCHICAL_ALGOS",
    "MODES",
    "SubgoalEpisode",
    "VIEWS",
    "env_goal",
    "goal_dim_labels",
    "maze_walls",
    "plot_subgoal_episodes",
    "plot_subgoals",
    "record_episode",
    "record_episodes",
    "save_figure",
]
