"""The point-mass U-maze: walls really block, the reward is deceptive, a scripted path reaches the goal."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sb3_hier  # noqa: F401
from sb3_hier.envs.maze import PointMazeEnv


def _waypoint_rollout(env: PointMazeEnv, seed: int = 0) -> tuple[int, dict]:
    """Drive through the U (right, up, left) with a PD controller; returns steps taken and the last info."""
    waypoints = [env.cell_center(3, 3), env.cell_center(1, 3), env.goal]
    obs, info = env.reset(seed=seed)
    k = 0
    for t in range(env.horizon):
        if k < 2 and np.linalg.norm(waypoints[k] - obs[:2]) < 0.4 * env.cell:
            k += 1
        action = np.clip(3 * (waypoints[k] - obs[:2]) - 8 * obs[2:], -1, 1)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return t + 1, info
    return env.horizon, info


@pytest.mark.parametrize("env_id", ["sb3_hier/PointUMaze-v0", "sb3_hier/PointUMaze2x-v0", "sb3_hier/PointUMazeSparse-v0"])
def test_check_env_and_scripted_path_succeeds(env_id):
    env = gym.make(env_id).unwrapped
    check_env(env, skip_render_check=True)
    steps, info = _waypoint_rollout(env)
    assert info["is_success"] and steps < env.horizon
    assert env.goal_spec.dims == (0, 1)


def test_wall_blocks_the_straight_line_and_the_point_slides():
    env = PointMazeEnv()
    env.reset(seed=0)
    start_y = env.start[1]
    for _ in range(60):  # push straight up towards the goal: the wall between S and G stops it
        obs, *_ = env.step(np.array([0.0, 1.0]))
    assert obs[1] < start_y + env.cell  # still in the bottom corridor
    assert obs[3] == 0.0  # the velocity into the wall is zeroed
    x_before = obs[0]
    for _ in range(5):  # pushing up-right slides along the wall to the right
        obs, *_ = env.step(np.array([1.0, 1.0]))
    assert obs[0] > x_before + 0.3
    assert not env.is_wall(obs[:2])


def test_dense_reward_is_deceptive():
    env = PointMazeEnv()
    env.reset(seed=0)
    # just under the wall below the goal is closer (higher reward) than the corridor cell the path must pass through
    below_goal = env.cell_center(3, 1) + np.array([0.0, 0.45 * env.cell])
    on_path = env.cell_center(3, 3)
    assert np.linalg.norm(below_goal - env.goal) < np.linalg.norm(on_path - env.goal)
    assert env.is_wall(env.cell_center(2, 1)) and not env.is_wall(env.cell_center(2, 3))


def test_random_actions_do_not_solve_it():
    env = PointMazeEnv()
    successes = 0
    for ep in range(5):
        env.reset(seed=ep)
        for _ in range(env.horizon):
            *_, terminated, truncated, info = env.step(env.action_space.sample())
            if terminated or truncated:
                break
        successes += info["is_success"]
    assert successes == 0


def test_bad_arguments_name_themselves():
    with pytest.raises(ValueError, match="reward_type"):
        PointMazeEnv(reward_type="shaped")
    with pytest.raises(ValueError, match="exactly one 'S'"):
        PointMazeEnv(layout=("###", "#.#", "###"))
