"""Fraction of saturated deterministic actions (|a| > 0.99 per dim) of a DDPG / HierarchicalDDPG model on 3 seeded Lift episodes.

usage: python sat.py MODEL.zip [ddpg|hddpg]
"""
import json, sys
import numpy as np, gymnasium as gym, sb3_hier  # noqa: F401
from stable_baselines3 import DDPG
algo = sys.argv[2] if len(sys.argv) > 2 else "ddpg"
if algo == "hddpg":
    m = sb3_hier.HierarchicalDDPG.load(sys.argv[1], device="cpu")
    kw = dict(goal_blocks=(("eef_pos", 0.2),))
else:
    m = DDPG.load(sys.argv[1], device="cpu")
    kw = {}
env = gym.make("sb3_hier/PandaLift-v0", controller="OSC_POSITION", horizon=100, task_kwargs={"lift_reward": 1.0}, **kw)
acts, rets = [], []
for ep in range(3):
    obs, _ = env.reset(seed=10000 + ep); R = 0.0; state = None; start = np.array([True])
    for _ in range(100):
        a, state = m.predict(obs, state=state, episode_start=start, deterministic=True); acts.append(a); start = np.array([False])
        obs, r, term, trunc, _ = env.step(a); R += r
        if term or trunc: break
    rets.append(R)
acts = np.array(acts)
print(json.dumps({"model": sys.argv[1], "saturated_fraction_per_dim": (np.abs(acts) > 0.99).mean(0).round(3).tolist(),
                  "mean_abs_action": np.abs(acts).mean(0).round(3).tolist(), "returns": np.round(rets, 3).tolist()}))
