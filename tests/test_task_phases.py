"""Task phases of the Panda envs (approach, grasp, lift, end state) read from the simulator, and the timeline picture
of ``sb3-hier plot-subgoals`` that shades them."""

from __future__ import annotations

import itertools

import gymnasium as gym
import numpy as np
import pytest

from sb3_hier import HierarchicalSAC
from sb3_hier.envs.experts import ScriptedExpert
from sb3_hier.envs.phases import PHASES, phase_names, task_phase
from sb3_hier.experiments.subgoal_timeline import plot_subgoal_timeline
from sb3_hier.experiments.subgoals import plot_subgoals, record_episode


def _expert_phases(task: str, seed: int = 3, horizon: int = 150) -> tuple[list[str], bool]:
    env = gym.make(f"sb3_hier/Panda{task}-v0", controller="OSC_POSITION", horizon=horizon)
    expert = ScriptedExpert(env)
    obs, _ = env.reset(seed=seed)
    names = phase_names(env)
    seq, done, success, start = [names[task_phase(env)]], False, False, np.array([True])
    while not done:
        action, _ = expert.predict(obs, episode_start=start)
        start = np.array([False])
        obs, _, terminated, truncated, info = env.step(action)
        seq.append(names[task_phase(env)])
        success = success or bool(info["is_success"])
        done = terminated or truncated
    env.close()
    return [name for name, _ in itertools.groupby(seq)], success


@pytest.mark.parametrize("task", ["Stack", "PickPlace", "Lift", "Reach"])
def test_the_scripted_expert_passes_through_every_phase_in_order(task):
    order, success = _expert_phases(task)
    assert success
    assert order == list(PHASES[task])


def test_a_released_cube_on_the_table_is_not_lifted_and_a_raised_one_is():
    env = gym.make("sb3_hier/PandaLift-v0", controller="OSC_POSITION", horizon=10)
    env.reset(seed=0)
    assert phase_names(env)[task_phase(env)] == "approach"
    rs = env.unwrapped.robosuite_env
    # move the cube 10 cm up (free joint: position is the first 3 qpos entries), nothing holds it: lifted
    addr = rs.sim.model.get_joint_qpos_addr(rs.cube.joints[0])[0]
    rs.sim.data.qpos[addr + 2] += 0.10
    rs.sim.forward()
    assert phase_names(env)[task_phase(env)] == "lift"
    env.close()


def test_phases_refuse_a_non_panda_env():
    with pytest.raises(TypeError, match="Panda env"):
        phase_names(gym.make("sb3_hier/PointUMaze-v0"))


@pytest.fixture(scope="module")
def lift_model():
    env = gym.make("sb3_hier/PandaLift-v0", controller="OSC_POSITION", horizon=30)
    model = HierarchicalSAC("MlpPolicy", env, policy_kwargs=dict(net_arch=[16]), learning_starts=50, batch_size=16,
                            manager_kwargs={"batch_size": 4}, manager_period=5, seed=0)  # fmt: skip
    model.learn(80)
    return model, env


def test_recorded_panda_episode_has_a_phase_per_state_and_the_timeline_is_a_real_png(lift_model, tmp_path):
    model, env = lift_model
    ep = record_episode(model, env, seed=5)
    assert ep.phase_names == PHASES["Lift"]
    assert ep.phases is not None and ep.phases.shape == (ep.length + 1,)
    assert ep.phases[0] == 0 and set(ep.phases.tolist()) <= {0, 1, 2}
    png = plot_subgoal_timeline([ep, ep], tmp_path / "t.png", "sb3_hier/PandaLift-v0", env)
    import matplotlib.pyplot as plt

    img = plt.imread(png)
    assert img.shape[0] > 300 and img[..., :3].std() > 0.05


def test_auto_view_is_the_timeline_on_panda_and_bad_views_are_refused(lift_model, tmp_path):
    model, _ = lift_model
    path = tmp_path / "m.zip"
    model.save(path)
    kwargs = dict(algo="hsac", env="sb3_hier/PandaLift-v0", env_kwargs={"controller": "OSC_POSITION", "horizon": 30})
    res = plot_subgoals(path, out=tmp_path / "auto.png", **kwargs)
    timeline = plot_subgoals(path, out=tmp_path / "timeline.png", view="timeline", **kwargs)
    plane = plot_subgoals(path, out=tmp_path / "plane.png", view="plane", **kwargs)
    assert res["png"].read_bytes() == timeline["png"].read_bytes()
    assert plane["png"].read_bytes() != timeline["png"].read_bytes()
    with pytest.raises(ValueError, match="--view 'map'"):
        plot_subgoals(path, out=tmp_path / "x.png", view="map", **kwargs)


def test_goal_dims_are_named_from_the_env_goal_spec(lift_model):
    from sb3_hier.experiments.subgoals import goal_dim_labels

    model, env = lift_model
    dims = model.policy.goal_box.dims
    labels = goal_dim_labels(env, dims)
    # Lift's default sub-goal: the hand's and the cube's positions, named and indexed as the observation lays them out
    blocks = ["eef_pos"] * 3 + ["cube_pos"] * 3
    assert labels == [f"{b}_{axis} (obs[{int(d)}])" for b, axis, d in zip(blocks, "xyzxyz", dims)]
    assert list(dims[:3]) == list(env.unwrapped.obs_indices("eef_pos"))
    assert goal_dim_labels(None, dims) == [f"obs[{int(d)}]" for d in dims]
