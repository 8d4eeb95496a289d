"""gymnasium-robotics envs for sb3_hier: registered ids, made lazily, with SB3's ``is_success`` info key.

``sb3_hier/PointMaze_UMaze-v3``, ``…UMazeDense-v3``, ``…Medium-v3``, ``…MediumDense-v3`` and
``sb3_hier/AntMaze_UMaze-v5`` are gymnasium-robotics' envs of the same name wrapped in :class:`SuccessInfo`;
``sb3_hier/FetchPush-v4`` and ``sb3_hier/FetchPickAndPlace-v4`` are gymnasium-robotics' own (50 steps, sparse reward,
``is_success`` in info, registered here so that the CLI and the zoo configs need no import). The sparse maze
ones are made with ``continuing_task=False`` (an episode ends when the goal is reached); the ``Dense`` ones keep
gymnasium-robotics' default ``continuing_task=True`` (the episode runs to its time limit), because their reward
exp(−distance) is positive at every step: ending the episode at the goal would make reaching it worth less than
hovering just outside the 0.45 success radius (see :func:`make_robotics_env`). Their observations are Dicts
(``achieved_goal``, ``desired_goal``, ``observation``), which ``HierarchicalSAC("MultiInputPolicy", env, ...)`` takes
as they are. gymnasium-robotics (and MuJoCo) are imported only when one is made: ``pip install "sb3-hier[mazes]"``.
"""

from __future__ import annotations

import importlib
from typing import Any, SupportsFloat

import gymnasium as gym

__all__ = ["ROBOTICS_ENV_IDS", "SuccessInfo", "make_robotics_env"]

#: sb3_hier id -> gymnasium-robotics id
ROBOTICS_ENV_IDS: dict[str, str] = {
    "sb3_hier/PointMaze_UMaze-v3": "PointMaze_UMaze-v3",
    "sb3_hier/PointMaze_UMazeDense-v3": "PointMaze_UMazeDense-v3",
    "sb3_hier/PointMaze_Medium-v3": "PointMaze_Medium-v3",
    "sb3_hier/PointMaze_MediumDense-v3": "PointMaze_MediumDense-v3",
    "sb3_hier/AntMaze_UMaze-v5": "AntMaze_UMaze-v5",
    "sb3_hier/FetchPush-v4": "FetchPush-v4",
    "sb3_hier/FetchPickAndPlace-v4": "FetchPickAndPlace-v4",
}


class SuccessInfo(gym.Wrapper):
    """Copy ``info[source_key]`` (gymnasium-robotics: ``"success"``) to ``info["is_success"]`` at every step.

    SB3 reads ``is_success`` for ``rollout/success_rate`` (and ``EvalCallback``), as does
    :func:`sb3_hier.common.evaluation.evaluate_success`. An ``is_success`` the env already reports is left as it is;
    steps whose info lacks ``source_key`` are passed through unchanged.

    :param env: the env to wrap.
    :param source_key: the info key holding the env's own success flag.
    """

    def __init__(self, env: gym.Env, source_key: str = "success") -> None:
        if not isinstance(source_key, str) or not source_key:
            raise TypeError(f"source_key={source_key!r}: must be a non-empty str (the env's info key for success)")
        super().__init__(env)
        self.source_key = source_key

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self.source_key in info and "is_success" not in info:
            info = {**info, "is_success": bool(info[self.source_key])}
        return obs, reward, terminated, truncated, info


def make_robotics_env(robotics_id: str, continuing_task: bool | None = None, **kwargs: Any) -> gym.Env:
    """Make a gymnasium-robotics env (importing the package now); a maze is wrapped in :class:`SuccessInfo`.

    The env keeps gymnasium-robotics' own time limit (e.g. 300 steps in the PointMaze U-maze, 600 in the Medium maze,
    700 in AntMaze, 50 in the Fetch tasks). Success counts at any step of an episode
    (:func:`~sb3_hier.common.evaluation.evaluate_success`).

    :param robotics_id: its gymnasium-robotics id, e.g. ``"PointMaze_UMaze-v3"``.
    :param continuing_task: gymnasium-robotics' maze flag (the Fetch tasks have none); ``False`` ends the episode
        (``terminated``) at the goal. ``None`` (default) picks it from the reward: ``False`` for the sparse reward (1 at
        the goal, 0 elsewhere: ending there loses nothing), ``True`` for the dense reward exp(−distance). That reward
        is ≈ 0.6 per step just outside the success radius, so with termination at the goal a discounted return prefers
        hovering next to the goal for the rest of the episode (≈ 0.6 / (1 − γ)) over reaching it (one reward, then
        nothing).
    :param kwargs: further kwargs of the gymnasium-robotics env (``render_mode``, ``reward_type``, ``maze_map`` …).
    """
    try:
        robotics = importlib.import_module("gymnasium_robotics")
    except ImportError as e:
        raise ImportError(
            f"{robotics_id} needs gymnasium-robotics: pip install 'gymnasium-robotics>=1.4,<1.5' (or sb3-hier[mazes])"
        ) from e
    gym.register_envs(robotics)
    if "Maze" not in robotics_id:  # the Fetch tasks: 50 steps, is_success in info, no continuing_task flag
        if continuing_task is not None:
            raise ValueError(f"continuing_task={continuing_task!r}: only the mazes take it, not {robotics_id}")
        return gym.make(robotics_id, **kwargs)
    if continuing_task is None:
        reward_type = kwargs.get("reward_type", gym.spec(robotics_id).kwargs.get("reward_type", "sparse"))
        continuing_task = reward_type == "dense"
    elif not isinstance(continuing_task, bool):
        raise TypeError(f"continuing_task={continuing_task!r}: must be True, False or None (None: from the reward type)")
    return SuccessInfo(gym.make(robotics_id, continuing_task=continuing_task, **kwargs))
