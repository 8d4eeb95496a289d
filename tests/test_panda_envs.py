"""Tests of the robosuite Panda envs (real robosuite physics, short horizons to keep the suite fast)."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import sb3_hier.envs  # noqa: F401  (registers the env ids)
from sb3_hier.common.goals import find_goal_spec, resolve_goal_config
from sb3_hier.envs.experts import ScriptedExpert
from sb3_hier.envs.panda import CONTROLLERS, GOAL_BLOCKS, ROBOT_BLOCKS, TASK_BLOCKS, TASKS, PandaEnv

ALL_TASKS = list(TASKS)


def _rollout(env: gym.Env, seed: int, n_steps: int, action_seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for _ in range(n_steps):
        obs, reward, _, _, _ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        observations.append(obs)
        rewards.append(reward)
    return np.array(observations), np.array(rewards)


@pytest.mark.parametrize("task", ALL_TASKS)
def test_check_env_every_task(task: str) -> None:
    env = gym.make(f"sb3_hier/Panda{task}-v0", horizon=10)
    with warnings.catch_warnings():
        # An unbounded Box is the honest space for positions/velocities; gymnasium only warns about it.
        warnings.filterwarnings("ignore", message=".*infinity.*")
        gym_check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == env.observation_space.shape
    assert env.observation_space.contains(obs)
    assert env.action_space.shape == (8,)  # 7 joint torques + gripper
    assert "is_success" in info
    env.close()


@pytest.mark.parametrize("controller", ["OSC_POSE", "OSC_POSITION"])
def test_osc_controllers_action_size(controller: str) -> None:
    env = PandaEnv("Lift", controller=controller, horizon=5)
    assert env.action_space.shape == (CONTROLLERS[controller],)
    sb3_check_env(env, warn=False)
    env.close()


def test_observation_layout_matches_robosuite() -> None:
    env = PandaEnv("PickPlace", horizon=5)
    obs, _ = env.reset(seed=1)
    raw = env.robosuite_env._get_observations(force_update=True)
    expected_names = [name for name, _, _ in ROBOT_BLOCKS + TASK_BLOCKS["PickPlace"]]
    assert list(env.obs_names) == expected_names
    for name, key, size in ROBOT_BLOCKS + TASK_BLOCKS["PickPlace"]:
        idx = env.obs_indices(name)
        assert len(idx) == size
        np.testing.assert_allclose(obs[idx], raw[key], rtol=1e-6, atol=1e-6)
    assert (
        env.obs_indices("eef_pos", "cube_pos").tolist()
        == env.obs_indices("eef_pos").tolist() + env.obs_indices("cube_pos").tolist()
    )
    # The eef block really is the grip site's world position.
    site = env.robosuite_env.robots[0].eef_site_id["right"]
    np.testing.assert_allclose(obs[env.obs_indices("eef_pos")], env.sim.data.site_xpos[site], atol=1e-6)
    with pytest.raises(ValueError, match="unknown observation block 'nope'"):
        env.obs_indices("nope")
    env.close()


@pytest.mark.parametrize("task", ALL_TASKS)
def test_goal_spec_is_plain_data_on_the_right_dims(task: str) -> None:
    env = gym.make(f"sb3_hier/Panda{task}-v0", horizon=5)
    spec = find_goal_spec(env)  # through gymnasium's wrappers, as the algorithm reads it
    assert spec is not None
    u = env.unwrapped
    blocks = [name for name, _ in GOAL_BLOCKS[task]]
    assert list(spec.dims) == u.obs_indices(*blocks).tolist()
    assert all(r > 0 for r in spec.ranges) and len(spec.names) == len(spec.dims)
    dims, ranges = resolve_goal_config(env.observation_space, "auto", "auto", env=env)
    assert dims.tolist() == list(spec.dims) and ranges.shape == dims.shape
    env.close()


def test_goal_blocks_choose_the_sub_goal_and_reject_what_the_task_lacks() -> None:
    """``goal_blocks`` replaces the task's default sub-goal, and the algorithm's "auto" reads it."""
    env = gym.make("sb3_hier/PandaLift-v0", horizon=5, controller="OSC_POSITION", goal_blocks=(("eef_pos", 0.2),))
    u = env.unwrapped
    dims, ranges = resolve_goal_config(env.observation_space, "auto", "auto", env=env)
    assert dims.tolist() == u.obs_indices("eef_pos").tolist() and ranges.tolist() == pytest.approx([0.2] * 3)
    assert find_goal_spec(env).names == ("eef_pos_x", "eef_pos_y", "eef_pos_z")
    env.close()
    with pytest.raises(ValueError, match="goal_blocks.*target_pos.*unknown block"):
        PandaEnv("Lift", horizon=5, goal_blocks=(("target_pos", 0.1),))
    with pytest.raises(ValueError, match="half_range must be a number > 0"):
        PandaEnv("Lift", horizon=5, goal_blocks=(("eef_pos", 0.0),))
    with pytest.raises(ValueError, match="goal_blocks='eef_pos'.*unknown preset.*object_centric"):
        PandaEnv("Lift", horizon=5, goal_blocks="eef_pos")
    with pytest.raises(ValueError, match="listed twice"):
        PandaEnv("Lift", horizon=5, goal_blocks=(("eef_pos", 0.1), ("eef_pos", 0.2)))


@pytest.mark.parametrize("task", ["Lift", "Stack"])
def test_seeded_reset_reproducible(task: str) -> None:
    env_a = PandaEnv(task, horizon=50)
    env_b = PandaEnv(task, horizon=50)
    obs_a, rew_a = _rollout(env_a, seed=7, n_steps=8)
    obs_a2, rew_a2 = _rollout(env_a, seed=7, n_steps=8)  # same instance, after an episode
    obs_b, rew_b = _rollout(env_b, seed=7, n_steps=8)  # fresh instance
    np.testing.assert_array_equal(obs_a, obs_a2)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rew_a, rew_b)
    obs_c, _ = env_a.reset(seed=8)
    assert not np.array_equal(obs_c, obs_a[0])  # a different seed gives a different episode
    # Unseeded resets keep drawing new episodes.
    first, _ = env_a.reset()
    second, _ = env_a.reset()
    assert not np.array_equal(first, second)
    env_a.close()
    env_b.close()


def test_truncation_at_horizon_never_terminated() -> None:
    env = gym.make("sb3_hier/PandaReach-v0", horizon=6)
    env.reset(seed=0)
    flags = []
    for _ in range(6):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        flags.append((terminated, truncated))
        assert isinstance(info["is_success"], bool)
    assert flags == [(False, False)] * 5 + [(False, True)]
    env.reset()
    _, _, terminated, truncated, _ = env.step(env.action_space.sample())
    assert (terminated, truncated) == (False, False)  # the step counter restarts
    env.close()


def _place_body(env: PandaEnv, obj, pos: np.ndarray) -> None:
    """Teleport a free-jointed robosuite object to ``pos`` (upright, at rest) and recompute the derived state."""
    env.sim.data.set_joint_qpos(obj.joints[0], np.concatenate([pos, [1.0, 0.0, 0.0, 0.0]]))
    env.sim.data.qvel[:] = 0.0
    env.sim.forward()


def test_success_lift_state() -> None:
    env = PandaEnv("Lift", horizon=10)
    _, info = env.reset(seed=0)
    assert info["is_success"] is False
    rs = env.robosuite_env
    table_top = rs.model.mujoco_arena.table_offset[2]
    _place_body(env, rs.cube, np.array([0.0, 0.0, table_top + 0.15]))
    assert env.is_success()
    obs = env.get_obs()
    assert obs[env.obs_indices("cube_pos")][2] == pytest.approx(table_top + 0.15, abs=1e-5)
    _, reward, _, _, info = env.step(np.zeros(8))  # falls ~1 cm in one step: still lifted
    assert info["is_success"] is True and reward == pytest.approx(1.0)
    env.close()


def test_lift_reward_adds_the_climbed_fraction_while_grasped_and_never_beats_success() -> None:
    # Same seed, same expert actions: the reward term must not change the physics, only add w × climbed / 2.25
    # on the steps between grasp and success, where robosuite's own Lift reward is flat at (1 + 0.25) / 2.25 at most.
    runs = {}
    for w in (0.0, 1.0):
        env = PandaEnv("Lift", controller="OSC_POSITION", horizon=60, task_kwargs={"lift_reward": w})
        expert = ScriptedExpert(env)
        obs, _ = env.reset(seed=0)
        rewards, fractions, grasped, success = [], [], [], []
        rs = env.robosuite_env
        for _ in range(60):
            obs, reward, _, _, info = env.step(expert.act(obs))
            rewards.append(reward)
            fractions.append(rs.lift_fraction())
            grasped.append(rs._check_grasp(gripper=rs.robots[0].gripper, object_geoms=rs.cube))
            success.append(info["is_success"])
        runs[w] = (np.array(rewards), np.array(fractions), np.array(grasped), np.array(success), obs)
        env.close()
    r0, f0, g0, s0, obs0 = runs[0.0]
    r1, f1, g1, s1, obs1 = runs[1.0]
    np.testing.assert_array_equal(obs0, obs1)
    assert s0[-1] and np.array_equal(s0, s1)
    climbing = g1 & ~s1 & (f1 > 0)
    assert climbing.any(), "the expert never held the cube part-way up: the test sees nothing"
    np.testing.assert_allclose(r1 - r0, np.where(climbing, f1 / 2.25, 0.0), atol=1e-12)
    assert r1[~s1].max() <= 1.0 + 1e-12 and np.all(r1[s1] == 1.0)
    with pytest.raises(ValueError, match="lift_reward=1.5"):
        PandaEnv("Lift", controller="OSC_POSITION", task_kwargs={"lift_reward": 1.5})
    with pytest.raises(TypeError, match="lift_reward must be a number in \\[0, 1\\], got str 'high'"):
        PandaEnv("Lift", controller="OSC_POSITION", task_kwargs={"lift_reward": "high"})


def test_success_pickplace_state_and_sparse_reward() -> None:
    env = PandaEnv("PickPlace", horizon=10, reward_shaping=False)
    obs, info = env.reset(seed=3)
    assert info["is_success"] is False
    rs = env.robosuite_env
    target = obs[env.obs_indices("target_pos")].astype(np.float64)
    np.testing.assert_allclose(target, rs.target_pos, atol=1e-6)
    # Cube resting on the table right below the target: not a success (targets are >= 0.08 m above a resting cube).
    _place_body(env, rs.cube, np.array([target[0], target[1], rs.table_offset[2] + 0.021]))
    assert not env.is_success()
    _, reward, _, _, info = env.step(np.zeros(8))
    assert reward == 0.0 and info["is_success"] is False  # sparse: nothing without success
    _place_body(env, rs.cube, target)
    assert env.is_success()
    env.close()


def test_success_stack_state() -> None:
    env = PandaEnv("Stack", horizon=20)
    _, info = env.reset(seed=0)
    assert info["is_success"] is False
    rs = env.robosuite_env
    cube_b = np.array(rs.sim.data.body_xpos[rs.cubeB_body_id])
    _place_body(env, rs.cubeA, cube_b + np.array([0.0, 0.0, 0.0455]))
    open_gripper = np.zeros(8)
    open_gripper[-1] = -1.0
    for _ in range(3):  # let the contact between A and B form
        _, _, _, _, info = env.step(open_gripper)
    assert info["is_success"] is True
    env.close()


@pytest.mark.parametrize("task", ["Reach", "Lift"])
def test_scripted_expert_reaches_success(task: str) -> None:
    env = PandaEnv(task, controller="OSC_POSITION", horizon=120)
    expert = ScriptedExpert(env)
    obs, _ = env.reset(seed=0)
    successes = []
    for _ in range(120):
        obs, _, _, _, info = env.step(expert.act(obs))
        successes.append(info["is_success"])
    assert not successes[0] and successes[-1], f"{task}: expert did not end in success"
    env.close()


def test_scripted_expert_reaches_under_joint_torque_and_drives_one_env() -> None:
    # the Cartesian PD law through the Jacobian transpose: the seed paper's control, the grip site within 5 cm
    env = PandaEnv("Reach", controller="JOINT_TORQUE", horizon=50)
    expert = ScriptedExpert(env)
    obs, _ = env.reset(seed=0)
    eef, target = env.obs_indices("eef_pos"), env.obs_indices("target_pos")
    start = np.linalg.norm(obs[target] - obs[eef])
    successes = []
    for _ in range(50):
        action = expert.act(obs)
        assert action.shape == (8,) and np.all(np.abs(action) <= 1.0)
        obs, _, _, _, info = env.step(action)
        successes.append(info["is_success"])
    assert start > 0.05 and not successes[0] and successes[-1]
    assert np.linalg.norm(obs[target] - obs[eef]) < 0.03
    with pytest.raises(ValueError, match="batch of 2 observations.*one env"):
        expert.predict(np.stack([obs, obs]))
    with pytest.raises(ValueError, match="torque_gains"):
        ScriptedExpert(env, torque_gains=(-1.0, 1.0))
    env.close()


def test_reach_success_moves_with_target() -> None:
    env = PandaEnv("Reach", horizon=5, reward_shaping=True)
    obs, _ = env.reset(seed=0)
    rs = env.robosuite_env
    assert not env.is_success()
    rs.target_pos = obs[env.obs_indices("eef_pos")].astype(np.float64) + np.array([0.0, 0.0, 0.03])
    assert env.is_success()  # 3 cm away, threshold 5 cm
    rs.target_pos = rs.target_pos + np.array([0.0, 0.0, 0.05])
    assert not env.is_success()
    env.close()


@pytest.mark.parametrize("k", [10.0, 3.0])
def test_reach_shaped_reward_is_one_minus_tanh_of_k_times_distance(k: float) -> None:
    env = PandaEnv("Reach", horizon=5, reward_shaping=True, task_kwargs={"distance_scale": k})
    obs, _ = env.reset(seed=0)
    rs = env.robosuite_env
    eef = obs[env.obs_indices("eef_pos")].astype(np.float64)
    for d in (0.1, 0.3):  # outside the 5 cm success ball
        rs.target_pos = eef + np.array([d, 0.0, 0.0])
        assert rs.reward() == pytest.approx(1.0 - np.tanh(k * rs.target_distance()), abs=1e-9)
    rs.target_pos = eef + np.array([0.0, 0.0, 0.01])
    assert rs.reward() == 1.0  # success pays the maximum
    env.close()
    with pytest.raises(ValueError, match="distance_scale"):
        PandaEnv("Reach", horizon=5, task_kwargs={"distance_scale": 0.0})


def test_joint_torque_action_moves_the_arm() -> None:
    # robosuite's stock JOINT_TORQUE config maps action 1 to 0.1 N·m, which moves the hand by 0.1 mm in 2.5 s; the
    # env scales actions to a fraction of the actuator limits instead.
    env = PandaEnv("Reach", horizon=20)
    obs0, _ = env.reset(seed=0)
    action = np.zeros(8, dtype=np.float32)
    action[1] = 1.0  # shoulder
    for _ in range(10):
        obs, *_ = env.step(action)
    moved = np.linalg.norm(obs[env.obs_indices("eef_pos")] - obs0[env.obs_indices("eef_pos")])
    assert moved > 0.02
    env.close()


def test_bad_arguments_raise_with_the_value() -> None:
    with pytest.raises(ValueError, match="task='Push'"):
        PandaEnv("Push")
    with pytest.raises(ValueError, match="controller='JOINT_VELOCITY'"):
        PandaEnv("Lift", controller="JOINT_VELOCITY")
    with pytest.raises(ValueError, match="horizon=0"):
        PandaEnv("Lift", horizon=0)
    with pytest.raises(ValueError, match="render_mode='human'"):
        PandaEnv("Lift", render_mode="human")
    with pytest.raises(ValueError, match="torque_scale=2"):
        PandaEnv("Lift", torque_scale=2)
    env = PandaEnv("Lift", horizon=5)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action has shape \(7,\)"):
        env.step(np.zeros(7))
    env.close()


def test_render_rgb_array_or_clear_error() -> None:
    try:
        env = PandaEnv("Lift", horizon=5, render_mode="rgb_array", render_size=(64, 48))
    except RuntimeError as e:  # no offscreen GL on this machine: the error must say what to do
        assert "MUJOCO_GL" in str(e)
        return
    env.reset(seed=0)
    img = env.render()
    assert img is not None and img.shape == (48, 64, 3) and img.dtype == np.uint8
    assert img.std() > 1.0  # not a blank frame
    env.close()


@pytest.mark.skipif(sys.platform != "linux", reason="EGL vendor override is a glvnd (Linux) mechanism")
def test_render_without_gl_backend_gives_clear_error() -> None:
    # Point glvnd at no EGL vendor: creating the offscreen context must fail with our explanation.
    code = (
        "from sb3_hier.envs.panda import PandaEnv\n"
        "try:\n"
        "    PandaEnv('Reach', horizon=5, render_mode='rgb_array')\n"
        "except RuntimeError as e:\n"
        "    print('CLEAR' if 'MUJOCO_GL' in str(e) else 'UNCLEAR', e)\n"
        "else:\n"
        "    print('RENDERED')\n"
    )
    env = {**os.environ, "MUJOCO_GL": "egl", "__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/egl_vendor.json"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert "UNCLEAR" not in out.stdout and "Traceback" not in out.stdout
    assert out.stdout.startswith(("CLEAR", "RENDERED")), out.stdout + out.stderr


def test_hierarchical_sac_reads_the_goal_spec() -> None:
    # The env's contract with the algorithm: goal_dims="auto" picks the env's GoalSpec, and training runs end to end.
    from sb3_hier.hsac import HierarchicalSAC

    env = gym.make("sb3_hier/PandaReach-v0", horizon=20)
    model = HierarchicalSAC(
        "MlpPolicy",
        env,
        policy_kwargs={"net_arch": [16, 16]},
        learning_starts=20,
        batch_size=8,
        buffer_size=500,
        manager_kwargs={"batch_size": 4, "buffer_size": 100},
        seed=0,
    )
    assert list(model.goal_dims) == env.unwrapped.obs_indices("eef_pos").tolist()
    model.learn(40)
    env.close()


def _composite(env: PandaEnv):
    return env.robosuite_env.robots[0].composite_controller


@pytest.mark.parametrize("controller", ["JOINT_TORQUE", "OSC_POSE"])
def test_cached_controller_limits_are_bit_identical(controller: str) -> None:
    from robosuite.controllers.composite.composite_controller import CompositeController

    from sb3_hier.envs.panda import CACHED_LIMITS_CONTROLLER, cached_limits_controller_class

    cached = cached_limits_controller_class()
    stock = PandaEnv("Lift", controller=controller, horizon=50, cache_action_limits=False)
    fast = PandaEnv("Lift", controller=controller, horizon=50)
    # robosuite's factory built each class from the config's "type": no instance had its class swapped
    assert fast.robosuite_env.robots[0].composite_controller_config["type"] == CACHED_LIMITS_CONTROLLER
    assert type(_composite(fast)) is cached and type(_composite(stock)) is CompositeController
    for seed in (0, 1):  # a seeded reset is a hard one: the robots and their controllers are rebuilt
        obs_a, rew_a = _rollout(stock, seed=seed, n_steps=12)
        obs_b, rew_b = _rollout(fast, seed=seed, n_steps=12)
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_array_equal(rew_a, rew_b)
        assert type(_composite(fast)) is cached
    # a soft reset builds new controllers too, of the cached class again, with their own limits
    before = _composite(fast)
    obs_a, _ = stock.reset()
    obs_b, _ = fast.reset()
    assert _composite(fast) is not before and type(_composite(fast)) is cached
    np.testing.assert_array_equal(obs_a, obs_b)
    for action in np.random.default_rng(1).uniform(-1, 1, (5, *fast.action_space.shape)).astype(np.float32):
        step_a, step_b = stock.step(action), fast.step(action)
        np.testing.assert_array_equal(step_a[0], step_b[0])
        assert step_a[1:] == step_b[1:]
    np.testing.assert_array_equal(fast.robosuite_env.action_spec[0], stock.robosuite_env.action_spec[0])
    np.testing.assert_array_equal(fast.robosuite_env.action_spec[1], stock.robosuite_env.action_spec[1])
    stock.close()
    fast.close()


def test_cached_controller_limits_are_computed_again_when_the_controllers_are_reloaded() -> None:
    from robosuite.controllers.composite.composite_controller import CompositeController

    env = PandaEnv("Lift", horizon=10)
    robot, controller = env.robosuite_env.robots[0], _composite(env)
    limits = controller.action_limits
    assert controller.action_limits is limits  # served from the cache
    np.testing.assert_array_equal(limits, CompositeController.action_limits.fget(controller))
    # load_controller_config (robosuite's call that creates the part controllers) with other arm input limits
    parts = {name: dict(part) for name, part in robot.part_controller_config.items()}
    parts["right"].update(input_max=0.5, input_min=-0.5)
    specific = robot.composite_controller_config.get("composite_controller_specific_configs", {})
    controller.load_controller_config(parts, specific)
    low, high = controller.action_limits
    np.testing.assert_array_equal(high, [0.5] * 7 + [1.0])
    np.testing.assert_array_equal(low, [-0.5] * 7 + [-1.0])
    np.testing.assert_array_equal((low, high), CompositeController.action_limits.fget(controller))
    env.close()


def test_cached_limits_controller_is_robosuites_registered_composite_type() -> None:
    import pickle

    from robosuite.controllers import ALL_COMPOSITE_CONTROLLERS

    from sb3_hier.envs import panda

    cls = panda.cached_limits_controller_class()
    assert panda.CACHED_LIMITS_CONTROLLER in ALL_COMPOSITE_CONTROLLERS and cls.name == panda.CACHED_LIMITS_CONTROLLER
    assert cls is panda.cached_limits_controller_class() is panda.CachedLimitsCompositeController  # one per process
    assert pickle.loads(pickle.dumps(cls)) is cls
    assert panda.make_controller_config()["type"] == panda.CACHED_LIMITS_CONTROLLER
    assert panda.make_controller_config(cache_action_limits=False)["type"] == "BASIC"


def _reach_env() -> gym.Env:
    return gym.make("sb3_hier/PandaReach-v0", horizon=3)


@pytest.mark.slow
def test_subproc_vec_env_goal_spec_and_time_limit() -> None:
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = SubprocVecEnv([_reach_env, _reach_env])
    try:
        spec = find_goal_spec(vec)
        assert spec is not None and list(spec.dims) == [21, 22, 23]
        vec.seed(0)
        obs = vec.reset()
        assert obs.shape == (2, 38) and obs.dtype == np.float32
        assert not np.array_equal(obs[0], obs[1])  # SB3 seeds the workers with seed + rank
        for _ in range(3):
            obs, _, dones, infos = vec.step(np.zeros((2, 8), dtype=np.float32))
        assert dones.all()
        for info in infos:  # SB3's view of a horizon end: a truncation, with the true last observation
            assert info["TimeLimit.truncated"] is True and "terminal_observation" in info and "is_success" in info
    finally:
        vec.close()


@pytest.mark.parametrize(
    ("task", "relation"), [("Lift", "cube_pos"), ("PickPlace", "cube_to_target"), ("Stack", "cubeA_to_cubeB")]
)
def test_object_centric_goal_preset_addresses_the_objects_and_the_fingers(task, relation) -> None:
    env = PandaEnv(task, horizon=5, controller="OSC_POSITION", goal_blocks="object_centric")
    hand_to_object = "eef_to_cubeA" if task == "Stack" else "eef_to_cube"
    expected = [*env.obs_indices(hand_to_object), *env.obs_indices(relation), *env.obs_indices("gripper_qpos")]
    assert list(env.goal_spec.dims) == expected
    assert env.goal_spec.ranges == (0.2,) * 6 + (0.04,) * 2
    assert env.goal_spec.names[-2:] == ("gripper_qpos_0", "gripper_qpos_1")
    hand = PandaEnv(task, horizon=5, controller="OSC_POSITION", goal_blocks="hand")
    assert list(hand.goal_spec.dims) == list(hand.obs_indices("eef_pos")) and hand.goal_spec.ranges == (0.2,) * 3
    env.close()
    hand.close()
