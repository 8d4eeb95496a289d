"""Is the HSAC worker or the manager the bottleneck on Panda Reach? Evaluate a trained model's worker under an oracle manager.

Every ``manager_period`` steps the oracle sets the sub-goal to ``clip(target − eef, ±goal_range)``, the ideal
relative goal for Reach; in between it follows g' = s + g − s' as in training. The same seeded episodes are then run
with the model's own deterministic manager. Both use the deterministic worker. Prints, per mode, the success rate
(success at any step) and the mean fraction of each sub-goal still left at segment end (0 = reached, 1 = no progress).

    python benchmarks/reach_oracle.py runs/reach_torque/hsac/sb3_hier-PandaReach-v0_0 --controller JOINT_TORQUE
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np
import torch as th

import sb3_hier  # noqa: F401  (registers the env ids)
from sb3_hier import HierarchicalSAC
from sb3_hier.common.goals import default_subgoal_tolerance, goal_transition


def evaluate(model: HierarchicalSAC, env: gym.Env, oracle: bool, episodes: int, seed: int) -> dict[str, float]:
    """Success rate and sub-goal health of the deterministic worker under the oracle's or the model's own goals.

    :param model: a trained HierarchicalSAC on Panda Reach (its ``goal_dims`` are the grip-site position).
    :param env: the Reach env, built with the run's controller.
    :param oracle: ``True``: goal = clip(target − eef, ±goal_range); ``False``: the model's deterministic manager.
    :param episodes: episodes, seeded ``seed + k``.
    :param seed: seed of the first episode.
    """
    u = env.unwrapped
    eef, target = u.obs_indices("eef_pos"), u.obs_indices("target_pos")
    goal_range = model.policy.goal_range_t.detach().cpu().numpy()
    dims = np.asarray(model.goal_dims)
    # the training's rollout/subgoal_remaining rule: goals no larger than the sub-goal tolerance say nothing
    configured = model.worker_config.subgoal_tolerance
    tolerance = default_subgoal_tolerance(goal_range) if configured is None else configured
    successes, remaining = 0, []
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed + episode)
        success, t = False, 0
        goal = asked = np.zeros(len(dims))
        while True:
            if t % model.manager_period == 0:
                if oracle:
                    goal = np.clip(obs[target] - obs[eef], -goal_range, goal_range)
                else:
                    goal = model.policy.manager_goal(th.as_tensor(obs[None], dtype=th.float32), True).detach().numpy()[0]
                asked = goal.copy()
            with th.no_grad():
                obs_t, goal_t = th.as_tensor(obs[None], dtype=th.float32), th.as_tensor(goal[None], dtype=th.float32)
                action = model.policy.worker_action(obs_t, goal_t, deterministic=True).numpy()[0]
            next_obs, _, terminated, truncated, info = env.step(action)
            goal = goal_transition(obs, goal, next_obs, dims)  # g' = s + g - s', as in training and predict
            obs, t = next_obs, t + 1
            if t % model.manager_period == 0 and np.linalg.norm(asked) > tolerance:
                remaining.append(float(np.linalg.norm(goal) / np.linalg.norm(asked)))
            success = success or bool(info.get("is_success", False))
            if terminated or truncated:
                break
        successes += success
    left = float(np.mean(remaining)) if remaining else float("nan")
    return {"success_rate": successes / episodes, "subgoal_remaining": left}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", help="run folder with model.zip (an hsac run on sb3_hier/PandaReach-v0)")
    parser.add_argument("--controller", default="OSC_POSITION", help="the run's controller (its env_kwargs)")
    parser.add_argument("--horizon", type=int, default=50)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=10_000, help="seed of the first episode (the evaluations' 10000+k)")
    args = parser.parse_args()
    model = HierarchicalSAC.load(f"{args.run}/model.zip", device="cpu")
    env = gym.make("sb3_hier/PandaReach-v0", controller=args.controller, horizon=args.horizon)
    result = {mode: evaluate(model, env, mode == "oracle", args.episodes, args.seed) for mode in ("oracle", "learned")}
    env.close()
    print(json.dumps({"run": args.run, **result}))


if __name__ == "__main__":
    main()
