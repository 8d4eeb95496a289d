"""sb3_hier: hierarchical reinforcement learning (HIRO-style two-level SAC) for Stable-Baselines3 and robosuite."""

from sb3_hier import envs  # noqa: F401  (registers the gymnasium ids)
from sb3_hier.common.behaviour_cloning import BehaviourCloning
from sb3_hier.common.critics import LayerNormSACPolicy
from sb3_hier.common.demo_buffers import DemoReplayBuffer, load_demonstrations
from sb3_hier.common.demonstrations import collect_demonstrations, read_demonstrations, write_demonstrations
from sb3_hier.common.goals import GoalSpec
from sb3_hier.envs.experts import ScriptedExpert
from sb3_hier.envs.wrappers import ForceDisturbance, FrictionRandomization, SensorNoise
from sb3_hier.hddpg import HierarchicalDDPG
from sb3_hier.hsac import HierarchicalSAC

__version__ = "0.1.0"
__all__ = [
    "BehaviourCloning",
    "DemoReplayBuffer",
    "ForceDisturbance",
    "FrictionRandomization",
    "GoalSpec",
    "HierarchicalDDPG",
    "HierarchicalSAC",
    "LayerNormSACPolicy",
    "ScriptedExpert",
    "SensorNoise",
    "__version__",
    "collect_demonstrations",
    "load_demonstrations",
    "read_demonstrations",
    "write_demonstrations",
]
