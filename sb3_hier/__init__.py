"""sb3_hier: hierarchical reinforcement learning (HIRO-style two-level SAC) for Stable-Baselines3 and robosuite."""

from sb3_hier import envs  # noqa: F401  (registers the gymnasium ids)
from sb3_hier.common.goals import GoalSpec
from sb3_hier.envs.experts import ScriptedExpert
from sb3_hier.envs.wrappers import ForceDisturbance, FrictionRandomization, SensorNoise
from sb3_hier.hddpg import HierarchicalDDPG
from sb3_hier.hsac import HierarchicalSAC

__version__ = "0.1.0"
__all__ = [
    "ForceDisturbance",
    "FrictionRandomization",
    "GoalSpec",
    "HierarchicalDDPG",
    "HierarchicalSAC",
    "ScriptedExpert",
    "SensorNoise",
    "__version__",
]
