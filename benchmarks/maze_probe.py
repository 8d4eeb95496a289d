"""Why does a trained HierarchicalSAC's deterministic policy stall on a gymnasium-robotics PointMaze? Probe both levels.

For each seeded deterministic evaluation episode (both levels' means, as ``predict(deterministic=True)``):

* at every manager decision, the manager's critic min(Q1, Q2)(s, g) over a 41 × 41 grid of sub-goals covering the goal
  box, against Q at the manager's mean sub-goal: if the critic's spread over goals is small and its argmax points away
  from the env's goal, the critic (not the actor's fit to it) is what stops the deterministic policy;
* at the state where the episode ends, the deterministic worker's displacement in one manager period c for sub-goals
  of two sizes in eight directions, and the displacement of full force from the same state: what the worker can
  actually deliver against what the goal box asks for;
* how many steps the episode ended at rest (the ball's position unchanged), and what the worker delivers there for
  the manager's own mean sub-goal: a deterministic fixed point is a state whose sub-goal the worker cannot move
  towards (e.g. into a wall), so the same state, and the same sub-goal, come back at every decision.

Output: one JSON object per episode on stdout and, with ``--out``, all of them in a JSON file::

    OMP_NUM_THREADS=1 python benchmarks/maze_probe.py runs/maze/pointmaze_medium_dense/hsac_0.zip \\
        --env sb3_hier/PointMaze_MediumDense-v3 --env-kwargs '{"continuing_task": true}' --seeds 10003 10002 \\
        --out results/maze/pointmaze_medium_dense/probe_hsac_0.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th

import sb3_hier  # noqa: F401  (registers the sb3_hier/ ids)
from sb3_hier import HierarchicalSAC
from sb3_hier.common.goals import goal_transition


def _min_q(policy: Any, flat: th.Tensor, scaled_goals: th.Tensor) -> np.ndarray:
    q1, q2 = policy.manager.critic(flat.expand(len(scaled_goals), -1), scaled_goals)
    return th.min(q1, q2).squeeze(-1).numpy()


def _restore(env: gym.Env, qpos: np.ndarray, qvel: np.ndarray) -> dict[str, np.ndarray]:
    """Put the ball back at ``qpos``, ``qvel`` and return the maze's observation there (gymnasium-robotics' PointMaze:
    observation = qpos ⊕ qvel, achieved_goal = the ball's xy, desired_goal = the env's goal)."""
    base = env.unwrapped
    base.point_env.set_state(qpos, qvel)  # type: ignore[attr-defined]
    data = base.point_env.data  # type: ignore[attr-defined]
    point = np.concatenate([data.qpos, data.qvel]).ravel()
    return {"observation": point.copy(), "achieved_goal": point[:2].copy(), "desired_goal": base.goal.copy()}  # type: ignore[attr-defined]


def _manager_mean(policy: Any, flat: th.Tensor) -> th.Tensor:
    """The deterministic manager's sub-goal in its [-1, 1] units (the mean of its tanh-Gaussian)."""
    return policy.manager.actor(flat, deterministic=True)


def _worker_rollout(policy: Any, env: gym.Env, obs: dict[str, np.ndarray], goal: np.ndarray, c: int) -> np.ndarray:
    """Displacement of the goal dims after c deterministic worker steps towards the fixed target obs + goal."""
    start = obs["achieved_goal"].copy()
    dims = np.arange(len(goal))  # achieved_goal holds exactly the goal dims
    for _ in range(c):
        flat = th.as_tensor(policy.flat_observation.flatten(obs)[None], dtype=th.float32)
        with th.no_grad():
            action = policy.worker_action(flat, th.as_tensor(goal[None], dtype=th.float32), deterministic=True).numpy()[0]
        next_obs = env.step(action)[0]
        # g' = s + g − s', the library's own goal transition (what the worker sees between manager decisions)
        goal = goal_transition(obs["achieved_goal"][None], goal[None], next_obs["achieved_goal"][None], dims)[0]
        obs = next_obs
    return obs["achieved_goal"] - start


def probe_episode(model: HierarchicalSAC, env: gym.Env, seed: int, grid_points: int = 41) -> dict[str, Any]:
    policy = model.policy
    c = policy.manager_period
    goal_range = policy.goal_range_t.cpu().numpy()  # half-widths of the goal box: the manager's [-1, 1] scaled
    axis = np.linspace(-1.0, 1.0, grid_points, dtype=np.float32)
    grid = th.as_tensor(np.stack(np.meshgrid(axis, axis), -1).reshape(-1, 2))
    obs, _ = env.reset(seed=seed)
    state, start, decisions, success = None, np.array([True]), [], False
    positions = [obs["achieved_goal"].copy()]
    for t in range(env.spec.max_episode_steps or 1000):  # type: ignore[union-attr]
        if t % c == 0:
            flat = th.as_tensor(policy.flat_observation.flatten(obs)[None], dtype=th.float32)
            with th.no_grad():
                mean = _manager_mean(policy, flat)
                q_grid = _min_q(policy, flat, grid)
                q_mean = float(_min_q(policy, flat, mean)[0])
            to_goal = obs["desired_goal"] - obs["achieved_goal"]
            best = grid[int(q_grid.argmax())].numpy() * goal_range
            cos_to_goal = float(best @ to_goal / (np.linalg.norm(best) * np.linalg.norm(to_goal) + 1e-8))
            decisions.append({
                "t": t,
                "distance_to_goal": round(float(np.linalg.norm(to_goal)), 3),
                "q_at_mean": round(q_mean, 2),
                "q_grid_max": round(float(q_grid.max()), 2),
                "q_grid_spread": round(float(q_grid.max() - q_grid.min()), 2),
                "mean_subgoal": (mean.numpy()[0] * goal_range).round(2).tolist(),
                "argmax_subgoal": best.round(2).tolist(),
                # cosine of the critic's preferred sub-goal with the straight line to the goal (walls may make < 0 right)
                "argmax_cos_to_goal": round(cos_to_goal, 2),
            })  # fmt: skip
        action, state = model.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.array([False])
        obs, _, terminated, truncated, info = env.step(action)
        success = success or bool(info.get("success", False))
        positions.append(obs["achieved_goal"].copy())
        if terminated or truncated:
            break
    # the worker at the final state: what it delivers in c steps, and what full force delivers
    data = env.unwrapped.point_env.data  # type: ignore[attr-defined]
    qpos, qvel = data.qpos.copy(), data.qvel.copy()
    end = {"position": obs["achieved_goal"].round(2).tolist(), "velocity": obs["observation"][2:4].round(2).tolist()}
    worker = []
    for size in (0.4, 0.8):
        for angle in np.arange(8) * np.pi / 4:
            goal = (size * np.array([np.cos(angle), np.sin(angle)])).astype(np.float32)
            moved = _worker_rollout(policy, env, _restore(env, qpos, qvel), goal, c)
            worker.append({"subgoal": goal.round(2).tolist(), "moved": moved.round(3).tolist(),
                           "left": round(float(np.linalg.norm(goal - moved)), 3)})  # fmt: skip
    # the fixed point: steps at the end during which the ball did not move, and the worker's c-step move from the end
    # state for the manager's mean sub-goal there (a sub-goal the worker cannot move towards keeps the state, and so
    # the deterministic sub-goal, unchanged)
    moved_per_step = np.linalg.norm(np.diff(np.asarray(positions), axis=0), axis=1)
    moving = np.flatnonzero(moved_per_step > 1e-4)
    rest_steps = len(moved_per_step) - (int(moving[-1]) + 1 if moving.size else 0)
    end_obs = _restore(env, qpos, qvel)
    with th.no_grad():
        end_flat = th.as_tensor(policy.flat_observation.flatten(end_obs)[None], dtype=th.float32)
        end_goal = (_manager_mean(policy, end_flat).numpy()[0] * goal_range).astype(np.float32)
    end_move = _worker_rollout(policy, env, end_obs, end_goal, c)
    end["rest_steps"] = rest_steps
    end["mean_subgoal"] = end_goal.round(2).tolist()
    end["worker_move_for_mean_subgoal"] = end_move.round(3).tolist()
    full_force = []
    for direction in ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)):
        obs = _restore(env, qpos, qvel)
        start_pos = obs["achieved_goal"].copy()
        for _ in range(c):
            obs = env.step(np.array(direction, dtype=np.float32))[0]
        full_force.append({"action": list(direction), "moved": (obs["achieved_goal"] - start_pos).round(3).tolist()})
    return {"seed": seed, "success": success, "steps": t + 1, "goal_range": goal_range.round(3).tolist(),
            "manager_period": c, "decisions": decisions, "end": end, "worker_at_end": worker,
            "full_force_at_end": full_force}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("model", help="HierarchicalSAC zip trained on a gymnasium-robotics PointMaze (maze.py's checkpoint)")
    parser.add_argument("--env", default="sb3_hier/PointMaze_MediumDense-v3")
    parser.add_argument("--env-kwargs", type=json.loads, default={}, help="JSON kwargs of gym.make")
    parser.add_argument("--seeds", type=int, nargs="+", default=[10_000, 10_001, 10_002, 10_003])
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    th.set_num_threads(1)
    model = HierarchicalSAC.load(args.model, device="cpu")
    env = gym.make(args.env, **args.env_kwargs)
    results = []
    for seed in args.seeds:
        result = probe_episode(model, env, seed)
        print(json.dumps(result), flush=True)
        results.append(result)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"model": args.model, "env": args.env, "env_kwargs": args.env_kwargs,
                                        "episodes": results}, indent=1))  # fmt: skip


if __name__ == "__main__":
    main()
