"""Fraction of saturated deterministic actions (|a| > 0.99 per dim) of a DDPG / HierarchicalDDPG model on 3 seeded
Panda Lift episodes (OSC_POSITION, horizon 100, lift_reward 1: the zoo Lift setting), with the mean |a| per dim and
the episode returns, as one JSON line. A deterministic actor pinned at the action bounds has stopped learning from
its critic's gradient (tanh saturated), whatever its return.

    python benchmarks/reproduce/action_saturation.py runs/lift_ddpg_saturation/lr1e-4/model.zip ddpg
"""

import argparse
import json
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3 import DDPG

import sb3_hier


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("model", help="model zip")
    parser.add_argument("algo", nargs="?", choices=["ddpg", "hddpg"], default="ddpg")
    parser.add_argument("--episodes", type=int, default=3)
    args = parser.parse_args()
    model: Any
    if args.algo == "hddpg":
        model = sb3_hier.HierarchicalDDPG.load(args.model, device="cpu")
        env_kwargs: dict[str, Any] = {"goal_blocks": (("eef_pos", 0.2),)}  # the zoo entry's hand-displacement sub-goals
    else:
        model = DDPG.load(args.model, device="cpu")
        env_kwargs = {}
    env = gym.make(
        "sb3_hier/PandaLift-v0", controller="OSC_POSITION", horizon=100, task_kwargs={"lift_reward": 1.0}, **env_kwargs
    )
    actions, returns = [], []
    for episode in range(args.episodes):
        obs, _ = env.reset(seed=10_000 + episode)  # fixed seeds: every model sees the same episodes
        total, state, start = 0.0, None, np.array([True])
        for _ in range(100):
            action, state = model.predict(obs, state=state, episode_start=start, deterministic=True)
            actions.append(action)
            start = np.array([False])
            obs, reward, terminated, truncated, _ = env.step(action)
            total += float(reward)
            if terminated or truncated:
                break
        returns.append(total)
    env.close()
    acts = np.array(actions)
    print(json.dumps({
        "model": args.model,
        "saturated_fraction_per_dim": (np.abs(acts) > 0.99).mean(0).round(3).tolist(),
        "mean_abs_action": np.abs(acts).mean(0).round(3).tolist(),
        "returns": np.round(returns, 3).tolist(),
    }))  # fmt: skip


if __name__ == "__main__":
    main()
