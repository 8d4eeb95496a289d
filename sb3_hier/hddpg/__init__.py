from sb3_hier.hddpg.hddpg import HierarchicalDDPG
from sb3_hier.hddpg.policies import HierarchicalDDPGPolicy, MlpPolicy

__all__ = ["HierarchicalDDPG", "HierarchicalDDPGPolicy", "MlpPolicy"]
