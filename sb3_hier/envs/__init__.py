"""Environments of sb3_hier, registered with gymnasium when ``sb3_hier`` (or ``sb3_hier.envs``) is imported.

* ``sb3_hier/PointMass-v0`` (sparse) and ``sb3_hier/PointMassDense-v0`` … a fast pure-numpy 2-D point mass that
  must reach a far target (tests, docs, benchmarks).
* ``sb3_hier/PointUMaze-v0`` (dense, deceptive), ``sb3_hier/PointUMaze2x-v0`` (twice the size) and
  ``sb3_hier/PointUMazeSparse-v0`` … HIRO's U-maze with the same point mass (:mod:`sb3_hier.envs.maze`).
* ``sb3_hier/Panda{Reach,Lift,PickPlace,Stack}-v0`` … robosuite Panda tasks (robosuite is imported lazily, on make).
* ``sb3_hier/PointMaze_{UMaze,UMazeDense,Medium,MediumDense}-v3`` and ``sb3_hier/AntMaze_UMaze-v5`` …
  gymnasium-robotics' mazes (Dict observations) with ``info["is_success"]``; the sparse ones end at the goal
  (``continuing_task=False``), the dense ones run to their time limit
  (:mod:`sb3_hier.envs.robotics`; gymnasium-robotics is imported lazily, on make).
"""

from gymnasium.envs.registration import register, registry

from sb3_hier.envs.maze import PointMazeEnv
from sb3_hier.envs.point import PointMassEnv
from sb3_hier.envs.robotics import ROBOTICS_ENV_IDS, SuccessInfo

__all__ = ["PointMassEnv", "PointMazeEnv", "SuccessInfo", "register_envs"]

#: id -> (entry point, default kwargs)
ENV_SPECS: dict[str, tuple[str, dict]] = {
    "sb3_hier/PointMass-v0": ("sb3_hier.envs.point:PointMassEnv", {}),
    "sb3_hier/PointMassDense-v0": ("sb3_hier.envs.point:PointMassEnv", {"reward_type": "dense"}),
    "sb3_hier/PointUMaze-v0": ("sb3_hier.envs.maze:PointMazeEnv", {}),
    "sb3_hier/PointUMaze2x-v0": ("sb3_hier.envs.maze:PointMazeEnv", {"scale": 2.0}),
    "sb3_hier/PointUMazeSparse-v0": ("sb3_hier.envs.maze:PointMazeEnv", {"reward_type": "sparse"}),
    "sb3_hier/PandaReach-v0": ("sb3_hier.envs.panda:PandaEnv", {"task": "Reach"}),
    "sb3_hier/PandaLift-v0": ("sb3_hier.envs.panda:PandaEnv", {"task": "Lift"}),
    "sb3_hier/PandaPickPlace-v0": ("sb3_hier.envs.panda:PandaEnv", {"task": "PickPlace"}),
    "sb3_hier/PandaStack-v0": ("sb3_hier.envs.panda:PandaEnv", {"task": "Stack"}),
    **{
        env_id: ("sb3_hier.envs.robotics:make_robotics_env", {"robotics_id": robotics_id})
        for env_id, robotics_id in ROBOTICS_ENV_IDS.items()
    },
}


def register_envs() -> None:
    """Register every sb3_hier env id with gymnasium (idempotent)."""
    for env_id, (entry_point, kwargs) in ENV_SPECS.items():
        if env_id not in registry:
            # No max_episode_steps here: each env truncates at its own horizon and reports it as `truncated`.
            register(id=env_id, entry_point=entry_point, kwargs=kwargs)


register_envs()
