"""``sb3-hier plot-subgoals``: the recorded sub-goals match the manager's clock and the env, the PNG is a real image,
walls come from sb3_hier's and gymnasium-robotics' mazes, and ``predict(manager_deterministic=...)`` samples only
the manager. One tiny HierarchicalSAC trained for 300 steps on the U-maze serves every test."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch as th

from sb3_hier import HierarchicalSAC
from sb3_hier.__main__ import main
from sb3_hier.envs import PointMassEnv, PointMazeEnv
from sb3_hier.experiments.subgoals import (
    SubgoalEpisode,
    env_goal,
    maze_walls,
    plot_subgoal_episodes,
    plot_subgoals,
    record_episode,
    record_episodes,
)

ENV = "sb3_hier/PointUMaze-v0"
C = 10  # manager_period


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """(model, zip path) of a tiny HierarchicalSAC after 300 steps on the U-maze."""
    model = HierarchicalSAC("MlpPolicy", ENV, policy_kwargs=dict(net_arch=[16]), learning_starts=100, batch_size=32,
                            manager_kwargs={"batch_size": 8}, manager_period=C, seed=0)  # fmt: skip
    model.learn(300)
    path = tmp_path_factory.mktemp("subgoals") / "model.zip"
    model.save(path)
    return model, path


def _read_png(path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.imread(path)


def _assert_real_png(path):
    assert path.is_file() and path.stat().st_size > 20_000
    img = _read_png(path)
    assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 300 and img.shape[2] in (3, 4)
    assert img[..., :3].std() > 0.05  # not a blank canvas


# ---- recording -----------------------------------------------------------------------------------------------------


def test_record_episode_decisions_every_c_steps_and_targets_are_position_plus_goal(trained):
    model, _ = trained
    env = PointMazeEnv(horizon=55)  # a last, shorter period
    ep = record_episode(model, env, seed=3)
    assert ep.length == 55 and ep.positions.shape == (56, 2) and ep.actions.shape == (55, 2)
    np.testing.assert_array_equal(ep.decision_steps, np.arange(0, 55, C))
    assert ep.relative.shape == ep.targets.shape == (6, 2)
    np.testing.assert_allclose(ep.targets, ep.positions[ep.decision_steps] + ep.relative, rtol=0, atol=1e-6)
    assert np.all(np.abs(ep.relative) <= model.goal_box.half_range + 1e-6)
    # the goal transition g' = s + g - s' keeps the target put for the whole period
    owner = np.searchsorted(ep.decision_steps, np.arange(ep.length), side="right") - 1
    np.testing.assert_allclose(ep.held_targets, ep.targets[owner], atol=1e-5)
    np.testing.assert_array_equal(ep.goal, env.goal)
    assert ep.manager_period == C and ep.goal_dims.tolist() == [0, 1] and ep.seed == 3 and not ep.success
    # the positions are the env's: replaying the recorded actions on the same seed gives the same x, y and rewards
    replay = PointMazeEnv(horizon=55)
    obs, _ = replay.reset(seed=3)
    xs, rewards = [obs[:2]], []
    for a in ep.actions:
        obs, r, *_ = replay.step(a)
        xs.append(obs[:2])
        rewards.append(r)
    np.testing.assert_allclose(ep.positions, np.stack(xs), atol=1e-6)
    np.testing.assert_allclose(ep.rewards, rewards)
    assert ep.episode_return == pytest.approx(sum(rewards))
    errors = ep.subgoal_errors()
    ends = [10, 20, 30, 40, 50, 55]
    np.testing.assert_allclose(errors, np.linalg.norm(ep.positions[ends] - ep.targets, axis=1), rtol=1e-6)
    assert ep.summary()["decisions"] == 6 and ep.summary()["steps"] == 55


def test_modes_sample_the_right_level_reproducibly(trained):
    model, _ = trained
    env = PointMazeEnv(horizon=30)
    rng_before = th.get_rng_state()
    det = record_episode(model, env, seed=1, mode="deterministic")
    sm = record_episode(model, env, seed=1, mode="stochastic-manager")
    again = record_episode(model, env, seed=1, mode="stochastic-manager")
    sto = record_episode(model, env, seed=1, mode="stochastic")
    assert th.equal(th.get_rng_state(), rng_before)  # sampling used its own seeded generator
    np.testing.assert_array_equal(sm.relative, again.relative)  # same seed, same sampled sub-goals
    np.testing.assert_array_equal(sm.actions, again.actions)
    assert not np.allclose(sm.relative, det.relative)
    assert not np.allclose(sto.actions, det.actions)
    # the worker stays deterministic under "stochastic-manager": its first action is the mean action for the goal
    policy = model.policy
    obs0 = th.as_tensor(np.concatenate([sm.positions[0], [0.0, 0.0]], dtype=np.float32))[None]
    mean = policy.worker_action(obs0, th.as_tensor(sm.relative[:1]), deterministic=True).detach().cpu().numpy()
    np.testing.assert_allclose(sm.actions[0], policy.unscale_action(mean)[0], atol=1e-6)
    eps = record_episodes(model, env, episodes=2, seed=7)
    assert [e.seed for e in eps] == [7, 8]
    with pytest.raises(ValueError, match=r"mode='greedy': expected one of deterministic, stochastic-manager, stochastic"):
        record_episode(model, env, mode="greedy")
    with pytest.raises(ValueError, match="episodes=0: must be >= 1"):
        record_episodes(model, env, episodes=0)


def test_record_episode_needs_a_hierarchical_model():
    from stable_baselines3 import SAC

    flat = SAC("MlpPolicy", PointMazeEnv(), policy_kwargs=dict(net_arch=[8]), learning_starts=0)
    with pytest.raises(TypeError, match="a SAC has no manager; sub-goals need a hierarchical model"):
        record_episode(flat, PointMazeEnv(horizon=5))


def test_predict_manager_deterministic_samples_only_the_manager(trained):
    model, _ = trained
    policy = model.policy
    obs = PointMazeEnv().reset(seed=0)[0]
    start = np.array([True])
    obs_t = th.as_tensor(obs)[None]
    mean_goal = policy.manager_goal(obs_t, deterministic=True).detach().cpu().numpy()

    def worker_mean(goal):
        scaled = policy.worker_action(obs_t, th.as_tensor(goal), deterministic=True).detach().cpu().numpy()
        return policy.unscale_action(scaled)[0]

    # None (default) follows `deterministic`, through the algorithm's predict and the policy's
    for predict in (model.predict, policy.predict):
        a, s = predict(obs, episode_start=start, deterministic=True)
        np.testing.assert_allclose(s[1], mean_goal, atol=1e-6)
        np.testing.assert_allclose(a, worker_mean(s[1]), atol=1e-6)
    # sampled sub-goals, deterministic worker
    goals = []
    for _ in range(2):
        a, s = model.predict(obs, episode_start=start, deterministic=True, manager_deterministic=False)
        np.testing.assert_allclose(a, worker_mean(s[1]), atol=1e-6)
        goals.append(s[1])
    assert not np.allclose(goals[0], goals[1]) and not np.allclose(goals[0], mean_goal)
    # deterministic sub-goals, sampled worker
    actions = []
    for _ in range(2):
        a, s = model.predict(obs, episode_start=start, deterministic=False, manager_deterministic=True)
        np.testing.assert_allclose(s[1], mean_goal, atol=1e-6)
        actions.append(a)
    assert not np.allclose(actions[0], actions[1])


# ---- walls and goals -----------------------------------------------------------------------------------------------


def test_walls_and_goal_of_sb3_hier_envs():
    maze = PointMazeEnv(scale=2.0)
    assert maze_walls(maze) == maze.wall_rectangles() and len(maze.wall_rectangles()) == int(maze.walls.sum())
    np.testing.assert_array_equal(env_goal(maze), maze.goal)
    point = PointMassEnv()
    obs, _ = point.reset(seed=4)
    assert maze_walls(point) is None
    np.testing.assert_allclose(env_goal(point), obs[4:6], atol=1e-6)


def _robotics_env(env_id):
    pytest.importorskip("mujoco")
    gr = pytest.importorskip("gymnasium_robotics")
    import gymnasium as gym

    gym.register_envs(gr)
    return gym.make(env_id)


@pytest.mark.parametrize("env_id", ["PointMaze_UMaze-v3", "AntMaze_UMaze-v5"])
def test_walls_of_gymnasium_robotics_mazes(env_id):
    env = _robotics_env(env_id)
    try:
        obs, _ = env.reset(seed=0)
        maze = env.unwrapped.maze
        s = maze.maze_size_scaling
        walls = maze_walls(env)
        assert len(walls) == sum(c == 1 for row in maze.maze_map for c in row) > 0
        assert all(w == h == s for _, _, w, h in walls)
        for x, y, w, h in walls:  # each rectangle's centre lies in a wall cell
            i, j = maze.cell_xy_to_rowcol(np.array([x + w / 2, y + h / 2]))
            assert maze.maze_map[i][j] == 1
        xs = [x for x, *_ in walls] + [x + w for x, _, w, _ in walls]
        ys = [y for _, y, *_ in walls] + [y + h for _, y, _, h in walls]
        half_w, half_l = maze.map_width * s / 2, maze.map_length * s / 2
        assert (min(xs), max(xs), min(ys), max(ys)) == pytest.approx((-half_w, half_w, -half_l, half_l))

        def inside(p):
            return any(x < p[0] < x + w and y < p[1] < y + h for x, y, w, h in walls)

        assert not inside(obs["achieved_goal"]) and not inside(env_goal(env))
        np.testing.assert_allclose(env_goal(env), obs["desired_goal"])
    finally:
        env.close()


def test_plot_draws_gymnasium_robotics_walls(tmp_path):
    env = _robotics_env("AntMaze_UMaze-v5")
    try:
        obs, _ = env.reset(seed=0)
        s = env.unwrapped.maze.maze_size_scaling
        # a synthetic one-decision episode: a step of half a cell towards a target one cell away
        xy = np.stack([obs["achieved_goal"], obs["achieved_goal"] + 0.5 * s]).astype(np.float32)
        target = xy[:1] + s
        ep = SubgoalEpisode(positions=xy, decision_steps=np.array([0]), relative=np.full((1, 2), s, np.float32),
                            targets=target, held_targets=target, actions=np.zeros((1, 8), np.float32), rewards=np.zeros(1),
                            success=False, goal=env_goal(env), seed=0, mode="deterministic", manager_period=10,
                            goal_dims=np.array([0, 1]))  # fmt: skip
        png = plot_subgoal_episodes([ep], tmp_path / "walls.png", "AntMaze_UMaze-v5", maze_walls(env), drift=True)
    finally:
        env.close()
    _assert_real_png(png)


# ---- the verb ------------------------------------------------------------------------------------------------------


def test_cli_writes_a_real_png(trained, tmp_path, capsys):
    _, zip_path = trained
    png = tmp_path / "out" / "ep.png"
    assert main(["plot-subgoals", str(zip_path), "--algo", "hsac", "--env", ENV, "--out", str(png)]) == 0
    _assert_real_png(png)
    out = capsys.readouterr().out.splitlines()
    row = json.loads(out[0])
    assert row["seed"] == 10_000 and row["mode"] == "deterministic" and row["decisions"] == -(-row["steps"] // C)
    assert out[-1] == f"written {png}"


def test_run_folder_and_python_api(trained, tmp_path, capsys):
    model, zip_path = trained
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(zip_path, run / "model.zip")
    (run / "run.json").write_text(json.dumps({"algo": "hsac", "env": ENV, "seed": 0}))
    assert main(["plot-subgoals", str(run), "--mode", "stochastic-manager", "--drift", "--env-kwarg", "horizon=40"]) == 0
    _assert_real_png(run / "subgoals.png")  # default: in the run folder, env from run.json
    res = plot_subgoals(run, tmp_path / "two.png", episodes=2, seed=5, env_kwargs={"horizon": 25}, model=model)
    _assert_real_png(res["png"])
    assert [s["seed"] for s in res["summary"]] == [5, 6] and all(e.length == 25 for e in res["episodes"])
    # user errors: one line, exit code 2
    (run / "run.json").write_text(json.dumps({"algo": "sac", "env": ENV, "seed": 0}))
    with pytest.raises(SystemExit) as exc:
        main(["plot-subgoals", str(run)])
    assert exc.value.code == 2
    assert "--algo 'sac': sub-goals need a hierarchical model; valid: hddpg, hsac" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["plot-subgoals", str(zip_path), "--algo", "hsac"])
    assert "is not in a run folder: pass --env" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["plot-subgoals", str(zip_path), "--algo", "hsac", "--env", ENV, "--episodes", "0"])
    assert "--episodes 0: must be >= 1" in capsys.readouterr().err


def test_hddpg_through_the_verb(tmp_path):
    from sb3_hier import HierarchicalDDPG

    model = HierarchicalDDPG("MlpPolicy", ENV, policy_kwargs=dict(net_arch=[16]), manager_period=5, seed=0)
    model.save(tmp_path / "hddpg.zip")
    png = tmp_path / "hddpg.png"
    argv = ["plot-subgoals", str(tmp_path / "hddpg.zip"), "--algo", "hddpg", "--env", ENV, "--env-kwarg", "horizon=23",
            "--mode", "stochastic", "--out", str(png)]  # fmt: skip
    assert main(argv) == 0
    _assert_real_png(png)
    ep = record_episode(model, PointMazeEnv(horizon=23), seed=0, mode="stochastic-manager")
    np.testing.assert_array_equal(ep.decision_steps, [0, 5, 10, 15, 20])
    np.testing.assert_allclose(ep.targets, ep.positions[ep.decision_steps] + ep.relative, atol=1e-6)
