"""The sub-goals of recorded episodes against time, one panel per goal dim, over the task's phases.

A plane picture (:func:`~sb3_hier.experiments.subgoals.plot_subgoal_episodes`) shows where a point mass went; a
manipulation episode is read against time instead: did the hand go down to the cube, close, rise and move over the
other cube, and did the manager's sub-goals lead each of those moves? Per goal dim (rows) and episode (columns),
the panel draws the state, the target the worker held at each step (s_t + g_t, constant between decisions under the
goal transition), a dot at each decision, and shades the background with the task phase the simulator was in
(:func:`sb3_hier.envs.phases.task_phase`: approach, grasp, lift, stacked / at target)::

    from sb3_hier.experiments.subgoals import record_episodes
    from sb3_hier.experiments.subgoal_timeline import plot_subgoal_timeline

    episodes = record_episodes(model, env, episodes=2)
    plot_subgoal_timeline(episodes, "stack_timeline.png", env_id="sb3_hier/PandaStack-v0", env=env)
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from sb3_hier.common.extras import require
from sb3_hier.experiments.subgoals import SubgoalEpisode, _episode_line, _pyplot, goal_dim_labels, save_figure

#: at most this many goal dims get a panel (the first ones)
MAX_DIMS = 6
#: background colour of each phase, by its position in the task's phase list
PHASE_COLORS = ("#f2f2f2", "#fde9c9", "#d6eaf8", "#d5f5e3", "#f5d5e8")


def _shade_phases(ax: Any, ep: SubgoalEpisode) -> None:
    if ep.phases is None:
        return
    phases = ep.phases
    change = np.flatnonzero(np.diff(phases)) + 1
    starts = np.r_[0, change]
    ends = np.r_[change, len(phases)]
    for s, e in zip(starts, ends):
        ax.axvspan(s - 0.5, e - 0.5, color=PHASE_COLORS[int(phases[s]) % len(PHASE_COLORS)], zorder=0, linewidth=0)


def plot_subgoal_timeline(
    episodes: Sequence[SubgoalEpisode],
    path: str | Path,
    env_id: str | None = None,
    env: gym.Env | None = None,
    title: str | None = None,
) -> Path:
    """Draw recorded episodes against time: a column per episode, a row per goal dim (at most :data:`MAX_DIMS`).

    :param episodes: from :func:`~sb3_hier.experiments.subgoals.record_episodes`.
    :param path: the PNG file.
    :param env_id: named in the title.
    :param env: the env, only to name the goal dims from its ``goal_spec``.
    :param title: replaces the first title line (default: the env id, the mode and c).
    :raises ValueError: when there are no episodes.
    """
    if not episodes:
        raise ValueError("episodes: need at least one recorded episode")
    plt = _pyplot()
    with require("plots", feature="sb3-hier plot-subgoals"):
        from matplotlib.patches import Patch

    ep0 = episodes[0]
    k = min(ep0.positions.shape[1], MAX_DIMS)
    n = len(episodes)
    fig, axes = plt.subplots(k, n, figsize=(6.5 * n + 0.5, 1.9 * k + 1.4), squeeze=False, sharex="col",
                             layout="constrained")  # fmt: skip
    labels = goal_dim_labels(env, ep0.goal_dims)
    for col, ep in enumerate(episodes):
        steps = np.arange(ep.positions.shape[0])
        for row in range(k):
            ax = axes[row, col]
            _shade_phases(ax, ep)
            ax.plot(steps, ep.positions[:, row], color="black", linewidth=1.6, label="state", zorder=3)
            # the held target as a step line with a break at each decision (a new target starts there)
            held = np.insert(ep.held_targets[:, row].astype(np.float64), ep.decision_steps[1:], np.nan)
            held_steps = np.insert(np.arange(ep.length, dtype=np.float64), ep.decision_steps[1:], np.nan)
            ax.plot(held_steps, held, color="tab:red", linewidth=1.2, linestyle="--", label="target held (s + g)",
                    zorder=4)  # fmt: skip
            if ep.decision_steps.size:
                ax.scatter(ep.decision_steps, ep.targets[:, row], color="tab:red", s=18, zorder=5,
                           label=f"sub-goal, every {ep.manager_period} steps")  # fmt: skip
            if col == 0:
                ax.set_ylabel(labels[row], fontsize=8)
            ax.grid(alpha=0.25, zorder=1)
        axes[0, col].set_title(_episode_line(ep), fontsize=9)
        axes[-1, col].set_xlabel("step")
    head = title or f"{env_id or 'env'} · {ep0.mode} · sub-goals every c = {ep0.manager_period} steps"
    fig.suptitle(head)
    handles, names = axes[0, 0].get_legend_handles_labels()
    seen = sorted({int(p) for ep in episodes if ep.phases is not None for p in ep.phases})
    for p in seen:
        handles.append(Patch(color=PHASE_COLORS[p % len(PHASE_COLORS)]))
        names.append(f"phase: {ep0.phase_names[p]}")
    fig.legend(handles, names, fontsize=8, loc="outside lower center", ncol=min(len(names), 7), frameon=False)
    return save_figure(fig, path)


__all__ = ["MAX_DIMS", "plot_subgoal_timeline"]
