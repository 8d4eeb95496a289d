"""Does a deterministic manager that takes its critic's argmax over a fixed sub-goal grid (plus the actor's mean)
escape the fixed points of the actor's mean? Evaluates saved HierarchicalSAC models on maze.py's 20 seeded
deterministic episodes, with the actor's mean (``det``) and with the critic's argmax (``det_critic_argmax``), one
JSON line per model::

    python benchmarks/reproduce/critic_argmax_probe.py sb3_hier/PointMaze_MediumDense-v3 '{"continuing_task": true}' \\
        runs/maze/pointmaze_medium_dense_150k/hsac_0.zip runs/maze/pointmaze_medium_dense_150k/hsac_1.zip
"""

import argparse
import json

import gymnasium as gym
import numpy as np
import torch as th

import sb3_hier  # noqa: F401  (registers the env ids)
from sb3_hier import HierarchicalSAC
from sb3_hier.common.evaluation import evaluate_success

EPISODES, FIRST_SEED = 20, 10_000  # maze.py's evaluation episodes


def critic_argmax_manager(policy, points_per_axis: int = 21):
    """A ``manager_goal`` that, when deterministic, picks the sub-goal of highest min(Q1, Q2) among the actor's mean
    and a grid over the goal box (the stochastic manager is left as it is)."""
    axis = np.linspace(-1.0, 1.0, points_per_axis, dtype=np.float32)
    grid = th.as_tensor(np.stack(np.meshgrid(*([axis] * policy.goal_dim)), -1).reshape(-1, policy.goal_dim))
    original = policy.manager_goal

    def manager_goal(obs: th.Tensor, deterministic: bool = False) -> th.Tensor:
        if not deterministic:
            return original(obs, deterministic)
        with th.no_grad():
            mean = policy.manager.actor(obs, deterministic=True)  # in the manager's [-1, 1] units
            chosen = []
            for i in range(len(obs)):
                candidates = th.cat([mean[i : i + 1], grid])
                q1, q2 = policy.manager.critic(obs[i : i + 1].expand(len(candidates), -1), candidates)
                chosen.append(candidates[int(th.min(q1, q2).squeeze(-1).argmax())])
            return th.stack(chosen) * policy.goal_range_t

    return manager_goal


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("env")
    parser.add_argument("env_kwargs", type=json.loads, help="JSON kwargs of gym.make")
    parser.add_argument("models", nargs="+", help="HierarchicalSAC zips")
    args = parser.parse_args()
    th.set_num_threads(1)
    for path in args.models:
        model = HierarchicalSAC.load(path, device="cpu")
        eval_env = gym.make(args.env, **args.env_kwargs)
        result = {"model": path, "det": evaluate_success(model, eval_env, EPISODES, FIRST_SEED)["success_rate"]}
        model.policy.manager_goal = critic_argmax_manager(model.policy)
        result["det_critic_argmax"] = evaluate_success(model, eval_env, EPISODES, FIRST_SEED)["success_rate"]
        print(json.dumps(result), flush=True)


if __name__ == "__main__":
    main()
