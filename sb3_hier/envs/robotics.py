"""gymnasium-robotics mazes for sb3_hier: registered ids, made lazily, with SB3's ``is_success`` info key.

``sb3_hier/PointMaze_UMaze-v3``, ``…UMazeDense-v3``, ``…Medium-v3``, ``…MediumDense-v3`` and
``sb3_hier/AntMaze_UMaze-v5`` are gymnasium-robotics' envs of the same name made with ``continuing_task=False`` (an
episode ends when the goal is reached) and wrapped in :class:`SuccessInfo`. Their observations are Dicts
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


def make_robotics_env(robotics_id: str, continuing_task: bool = False, **kwargs: Any) -> gym.Env:
    """Make a gymnasium-robotics env (importing the package now) and wrap it in :class:`SuccessInfo`.

    The env keeps gymnasium-robotics' own time limit (e.g. 300 steps in the PointMaze U-maze, 700 in AntMaze).

    :param robotics_id: its gymnasium-robotics id, e.g. ``"PointMaze_UMaze-v3"``.
    :param continuing_task: gymnasium-robotics' flag; ``False`` ends the episode (``terminated``) at the goal.
    :param kwargs: further kwargs of the gymnasium-robotics env (``render_mode``, ``reward_type``, ``maze_map`` …).
    """
    try:
        robotics = importlib.import_module("gymnasium_robotics")
    except ImportError as e:
        raise ImportError(
            f"{robotics_id} needs gymnasium-robotics: pip install 'gymnasium-robotics>=1.4,<1.5' (or sb3-hier[mazes])"
        ) from e
    gym.register_envs(robotics)
    return SuccessInfo(gym.make(robotics_id, continuing_task=continuing_task, **kwargs))
