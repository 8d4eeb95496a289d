"""Tests of the perturbation wrappers on the real robosuite Panda envs (short episodes)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from sb3_hier.envs.experts import ScriptedExpert
from sb3_hier.envs.panda import HAND_BODY, PandaEnv
from sb3_hier.envs.wrappers import ForceDisturbance, FrictionRandomization, SensorNoise

ZERO_TORQUE = np.zeros(8, dtype=np.float32)  # JOINT_TORQUE: gravity compensation only, the arm floats in place


def _hand_pos(env: gym.Env) -> np.ndarray:
    u = env.unwrapped
    return np.array(u.sim.data.xpos[u.sim.model.body_name2id(HAND_BODY)])


def _run(env: gym.Env, seed: int, n_steps: int, action_seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    out: dict[str, list] = {"obs": [obs], "reward": [], "success": []}
    for _ in range(n_steps):
        obs, reward, _, _, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        out["obs"].append(obs)
        out["reward"].append(reward)
        out["success"].append(info["is_success"])
    return {k: np.array(v) for k, v in out.items()}


@pytest.fixture(scope="module")
def lift_env() -> PandaEnv:
    env = PandaEnv("Lift", horizon=200)
    yield env
    env.close()


# -- ForceDisturbance ---------------------------------------------------------------------------------------------
def test_force_moves_the_hand_more_with_more_force(lift_env: PandaEnv) -> None:
    displacements = []
    for magnitude in (0.0, 5.0, 10.0, 15.0):
        env = ForceDisturbance(lift_env, magnitude, probability=1.0, duration=100)
        env.reset(seed=4)  # same seed → same push direction at every magnitude
        start = _hand_pos(env)
        forces = []
        for _ in range(10):
            _, _, _, _, info = env.step(ZERO_TORQUE)
            forces.append(info["applied_force"])
        displacements.append(float(np.linalg.norm(_hand_pos(env) - start)))
        np.testing.assert_allclose(np.linalg.norm(forces, axis=1), magnitude, rtol=1e-9)
    assert displacements[0] < 1e-6  # zero torque + gravity compensation: the hand stays put
    assert displacements[1] > 0.01  # 5 N for 0.5 s visibly moves the hand
    assert displacements[1] < displacements[2] < displacements[3], displacements


def test_zero_force_is_bit_identical_to_the_unwrapped_env(lift_env: PandaEnv) -> None:
    plain = _run(lift_env, seed=11, n_steps=25)
    wrapped = _run(ForceDisturbance(lift_env, 0.0, probability=1.0, duration=3), seed=11, n_steps=25)
    for key in plain:
        np.testing.assert_array_equal(plain[key], wrapped[key])


def test_force_schedule_and_clearing(lift_env: PandaEnv) -> None:
    env = ForceDisturbance(lift_env, 10.0, probability=1.0, duration=3, interval=2)
    _, info = env.reset(seed=0)
    assert not info["applied_force"].any()
    hand = lift_env.sim.model.body_name2id(HAND_BODY)
    on, xfrc_after = [], []
    for _ in range(10):
        _, _, _, _, info = env.step(ZERO_TORQUE)
        on.append(bool(np.linalg.norm(info["applied_force"]) > 0))
        xfrc_after.append(np.array(lift_env.sim.data.xfrc_applied[hand]))
    assert on == [True, True, True, False, False, True, True, True, False, False]
    for k, pushing_next in enumerate(on[1:] + [False]):
        # After the last step of a push the simulator holds no force any more.
        if on[k] and not pushing_next:
            assert not xfrc_after[k].any()
    env.reset(seed=0)
    assert not lift_env.sim.data.xfrc_applied.any()  # nothing leaks into the next episode


def test_force_survives_hard_resets() -> None:
    # With hard_reset=True every reset builds a new MjSim: the push must act on (and be cleared in) the new one.
    env = PandaEnv("Lift", horizon=50, hard_reset=True)
    wrapped = ForceDisturbance(env, 15.0, probability=1.0, duration=3, interval=100)
    sims = []
    for episode in range(3):
        wrapped.reset(seed=None if episode else 1)
        sim = env.sim
        sims.append(sim)
        hand = sim.model.body_name2id(HAND_BODY)
        start = _hand_pos(env)
        for k in range(3):
            _, _, _, _, info = wrapped.step(ZERO_TORQUE)
            held = np.array(sim.data.xfrc_applied[hand, :3])
            if k < 2:
                np.testing.assert_array_equal(held, info["applied_force"])  # still pushing
            else:
                assert not held.any()  # push over: cleared in the *current* simulator
        assert env.sim is sim
        assert np.linalg.norm(_hand_pos(env) - start) > 0.005
    assert len({id(s) for s in sims}) == 3  # robosuite really rebuilt the simulator every episode
    env.close()


def test_force_wrapper_rng_is_seeded_and_separate(lift_env: PandaEnv) -> None:
    def forces(seed: int) -> np.ndarray:
        env = ForceDisturbance(lift_env, 5.0, probability=0.5, duration=2)
        env.reset(seed=seed)
        return np.array([env.step(ZERO_TORQUE)[4]["applied_force"] for _ in range(12)])

    np.testing.assert_array_equal(forces(3), forces(3))
    assert not np.array_equal(forces(3), forces(4))


def test_force_bad_arguments(lift_env: PandaEnv) -> None:
    with pytest.raises(ValueError, match="magnitude=-1"):
        ForceDisturbance(lift_env, -1.0)
    with pytest.raises(ValueError, match="probability=1.5"):
        ForceDisturbance(lift_env, 5.0, probability=1.5)
    with pytest.raises(ValueError, match="duration=0"):
        ForceDisturbance(lift_env, 5.0, duration=0)
    with pytest.raises(ValueError, match="body='nose'"):
        ForceDisturbance(lift_env, 5.0, body="nose")
    with pytest.raises(ValueError, match="directions='up': expected one of 'any', 'horizontal'"):
        ForceDisturbance(lift_env, 5.0, directions="up")


def test_horizontal_pushes_slide_the_cube_without_lifting_it() -> None:
    # Lift's cube weighs 0.69 N: a 1.5 N push drawn on the sphere lifts it by itself (a "success" nobody earned),
    # one drawn in the x-y plane slides it along the table.
    env = PandaEnv("Lift", horizon=50)
    try:
        cube = env.sim.model.body_name2id(env.object_body)

        def heights_and_slide(directions: str | None) -> tuple[float, float, np.ndarray]:
            wrapped = (
                env
                if directions is None
                else ForceDisturbance(env, 1.5, probability=1.0, duration=5, body="object", directions=directions)
            )
            wrapped.reset(seed=0)
            start = np.array(env.sim.data.xpos[cube])
            heights, forces = [], []
            for _ in range(10):
                forces.append(wrapped.step(ZERO_TORQUE)[4].get("applied_force", np.zeros(3)))
                heights.append(float(env.sim.data.xpos[cube][2]))
            slide = float(np.linalg.norm(env.sim.data.xpos[cube][:2] - start[:2]))
            return max(heights), slide, np.array(forces)

        rest, still, _ = heights_and_slide(None)
        flat, slid, forces = heights_and_slide("horizontal")
        np.testing.assert_array_equal(forces[:, 2], 0.0)
        np.testing.assert_allclose(np.linalg.norm(forces, axis=1), 1.5)
        assert len({tuple(np.round(f, 6)) for f in forces}) == 2  # a new direction per push, in the plane
        assert still < 1e-3 and slid > 0.05  # pushed along the table ...
        assert flat < rest + 0.02  # ... and never off it (tipping over an edge raises its centre by ~1 cm)
        lifted, _, _ = heights_and_slide("any")
        assert lifted > rest + 0.05
    finally:
        env.close()


# -- SensorNoise ---------------------------------------------------------------------------------------------------
def test_sensor_noise_only_on_selected_blocks(lift_env: PandaEnv) -> None:
    clean = _run(lift_env, seed=5, n_steps=30)
    noisy_env = SensorNoise(lift_env, {"eef_pos": 0.01, "cube_pos": 0.02})
    noisy = _run(noisy_env, seed=5, n_steps=30)
    diff = noisy["obs"] - clean["obs"]
    eef, cube = lift_env.obs_indices("eef_pos"), lift_env.obs_indices("cube_pos")
    others = np.setdiff1d(np.arange(diff.shape[1]), np.r_[eef, cube])
    assert not diff[:, others].any()
    assert np.std(diff[:, eef]) == pytest.approx(0.01, rel=0.3)
    assert np.std(diff[:, cube]) == pytest.approx(0.02, rel=0.3)
    # Physics, reward and success come from the true state.
    np.testing.assert_array_equal(noisy["reward"], clean["reward"])
    again = _run(noisy_env, seed=5, n_steps=30)
    np.testing.assert_array_equal(again["obs"], noisy["obs"])  # seeded noise


def test_sensor_noise_by_index_and_errors(lift_env: PandaEnv) -> None:
    env = SensorNoise(lift_env, 0.1, indices=[0, 3])
    assert np.flatnonzero(env.std).tolist() == [0, 3]
    with pytest.raises(ValueError, match=r"indices=\[0, 99\]"):
        SensorNoise(lift_env, 0.1, indices=[0, 99])
    with pytest.raises(ValueError, match="std=-0.1"):
        SensorNoise(lift_env, -0.1)
    with pytest.raises(ValueError, match="unknown observation block 'nope'"):
        SensorNoise(lift_env, 0.1, blocks=["nope"])


# -- FrictionRandomization -----------------------------------------------------------------------------------------
def test_friction_really_changes_in_the_model(lift_env: PandaEnv) -> None:
    env = FrictionRandomization(lift_env, scale_range=(0.2, 0.4))
    names = env.geom_names()
    assert "cube_g0" in names and any("finger" in n for n in names)
    model = lift_env.sim.model
    ids = [model.geom_name2id(n) for n in names]
    nominal = np.array(model.geom_friction[ids])
    table = model.geom_name2id("table_collision")
    table_nominal = np.array(model.geom_friction[table])
    scales = []
    for _ in range(3):  # soft resets: the scale applies to the nominal value, it never compounds
        _, info = env.reset()
        scales.append(info["friction_scale"])
        np.testing.assert_allclose(model.geom_friction[ids, 0], nominal[:, 0] * info["friction_scale"])
        np.testing.assert_array_equal(model.geom_friction[ids, 1:], nominal[:, 1:])  # sliding only by default
        np.testing.assert_array_equal(model.geom_friction[table], table_nominal)
    assert len(set(scales)) == 3 and all(0.2 <= s <= 0.4 for s in scales)


def test_friction_mid_episode_changes_and_hard_reset() -> None:
    base = PandaEnv("Lift", horizon=30)
    env = FrictionRandomization(base, scale_range=(0.5, 1.5), change_interval=4)
    _, info = env.reset(seed=2)  # a seeded reset rebuilds the model: nominal values are re-read from it
    cube = base.sim.model.geom_name2id("cube_g0")
    seen = [info["friction_scale"]]
    for _ in range(8):
        _, _, _, _, info = env.step(ZERO_TORQUE)
        seen.append(info["friction_scale"])
        assert base.sim.model.geom_friction[cube, 0] == pytest.approx(env._nominal[0, 0] * info["friction_scale"])
    assert seen[0] == seen[4] != seen[5] == seen[8]  # new draws at steps 5, 9, ...
    assert env._nominal[0, 0] == pytest.approx(1.0)  # robosuite's cube friction, not a scaled leftover
    base.close()


def test_low_friction_makes_the_grasp_slip() -> None:
    # Behavioural check: the scripted expert lifts the cube at nominal friction and cannot with 1% of it.
    base = PandaEnv("Lift", controller="OSC_POSITION", horizon=90)
    results = {}
    for scale in (1.0, 0.01):
        env = FrictionRandomization(base, scale_range=(scale, scale))
        expert = ScriptedExpert(env)
        obs, _ = env.reset(seed=0)
        for _ in range(90):
            obs, _, _, _, info = env.step(expert.act(obs))
        results[scale] = info["is_success"]
    assert results == {1.0: True, 0.01: False}
    base.close()


def test_wrappers_compose_and_pass_check_env() -> None:
    base = PandaEnv("PickPlace", horizon=10)
    env = SensorNoise(ForceDisturbance(FrictionRandomization(base, change_probability=0.2), 10.0), 0.005, blocks=["eef_pos"])
    sb3_check_env(env, warn=False)
    _, info = env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert {"is_success", "applied_force", "friction_scale"} <= set(info)
    base.close()
