from sb3_hier.hsac.hsac import HierarchicalSAC
from sb3_hier.hsac.policies import HierarchicalSACPolicy, MlpPolicy

__all__ = ["HierarchicalSAC", "HierarchicalSACPolicy", "MlpPolicy"]
