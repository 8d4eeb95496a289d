"""Demonstrations: the hdf5 file holds what was recorded, the buffers hold what the file holds, each batch holds the
asked-for share of demo rows, and behaviour cloning moves the actor towards the demo actions."""

import json

import gymnasium as gym
import h5py
import numpy as np
import pytest
import torch as th
from stable_baselines3 import SAC, TD3
from stable_baselines3.common.buffers import ReplayBuffer

import sb3_hier.envs  # noqa: F401
from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.behaviour_cloning import BehaviourCloning, behaviour_cloning_step
from sb3_hier.common.demo_buffers import DemoReplayBuffer, demo_rows, load_demonstrations
from sb3_hier.common.demonstrations import (
    Episode,
    collect_demonstrations,
    read_demonstrations,
    recorded_env,
    write_demonstrations,
)
from sb3_hier.common.goals import goal_transition, intrinsic_reward
from sb3_hier.experiments.demos import DemoSettings
from sb3_hier.experiments.resume import enlarged_replay_buffer

PANDA = dict(controller="OSC_POSITION", horizon=25)


class RandomExpert:
    """A seeded random policy with the expert interface (for envs without a scripted expert)."""

    def __init__(self, env, seed=0):
        self.space = env.action_space
        self.rng = np.random.default_rng(seed)

    def reset(self):
        pass

    def act(self, obs):
        return self.rng.uniform(self.space.low, self.space.high).astype(np.float32)


@pytest.fixture(scope="module")
def panda_env():
    env = gym.make("sb3_hier/PandaLift-v0", **PANDA)
    yield env
    env.close()


@pytest.fixture(scope="module")
def panda_episodes(panda_env):
    return collect_demonstrations(panda_env, 2, action_noise=0.1, seed=3)


@pytest.fixture
def maze_env():
    return gym.make("sb3_hier/PointUMaze-v0", max_episode_steps=23)


def maze_episodes(env, n=3):
    return collect_demonstrations(env, n, expert=RandomExpert(env), seed=0)


# ---------------------------------------------------------------- the file
def test_file_round_trip_and_layout(panda_env, panda_episodes, tmp_path):
    path = write_demonstrations(tmp_path / "d.hdf5", panda_episodes, panda_env, "sb3_hier/PandaLift-v0", PANDA)
    back = read_demonstrations(path, panda_env)
    assert len(back) == 2
    for a, b in zip(panda_episodes, back):
        assert np.array_equal(a.observations, b.observations)
        assert np.array_equal(a.actions, b.actions)
        assert np.array_equal(a.rewards, b.rewards)
        assert (a.success, a.seed, a.terminated) == (b.success, b.seed, b.terminated)
        assert np.array_equal(a.states, b.states)
    with h5py.File(path) as f:
        data = f["data"]
        assert data.attrs["total"] == 2 * 25
        assert json.loads(data.attrs["env_args"])["env_name"] == "ShapedLift"
        demo = data["demo_1"]
        assert demo.attrs["num_samples"] == 25 and demo.attrs["seed"] == 4
        assert demo["dones"][-1] == 1 and demo["dones"][:-1].sum() == 0
        # one dataset per robosuite observable, the flat observation's slices
        eef = panda_env.unwrapped.obs_indices("eef_pos")
        assert np.array_equal(demo["obs/robot0_eef_pos"][:], panda_episodes[1].observations[:-1, eef])
        cube = panda_env.unwrapped.obs_indices("cube_pos")
        assert np.array_equal(demo["next_obs/cube_pos"][-1], panda_episodes[1].observations[-1, cube])


def test_env_kwargs_that_json_cannot_hold_are_refused(maze_env, tmp_path):
    episodes = maze_episodes(maze_env, n=1)
    ok = write_demonstrations(tmp_path / "ok.hdf5", episodes, maze_env, "x", {"blocks": (("eef_pos", 0.2),), "n": None})
    assert recorded_env(ok) == ("x", {"blocks": [["eef_pos", 0.2]], "n": None})
    for bad in ({"scale": np.float32(0.5)}, {"blocks": [("eef_pos", object())]}, {"nested": {1: "a"}}):
        key = next(iter(bad))
        with pytest.raises(TypeError, match=rf"env_kwargs\['{key}'\]"):
            write_demonstrations(tmp_path / "bad.hdf5", episodes, maze_env, "x", bad)
    assert not (tmp_path / "bad.hdf5").exists()


def test_expert_noise_changes_actions_and_stays_in_bounds(panda_env):
    clean = collect_demonstrations(panda_env, 1, seed=3)[0]
    noisy = collect_demonstrations(panda_env, 1, action_noise=0.3, seed=3)[0]
    assert not np.allclose(clean.actions, noisy.actions)
    assert noisy.actions.min() >= -1 and noisy.actions.max() <= 1
    assert np.array_equal(clean.observations[0], noisy.observations[0])  # same reset seed, same start


def test_robomimic_file_without_terminals_and_extra_keys(panda_env, panda_episodes, tmp_path):
    # a robomimic-style file: extra observables, no "terminals" (episodes end by time limit), demos out of order
    path = write_demonstrations(tmp_path / "d.hdf5", panda_episodes, panda_env)
    with h5py.File(path, "a") as f:
        for name in ("demo_0", "demo_1"):
            del f["data"][name]["terminals"]
            f["data"][name].create_dataset("obs/object", data=np.zeros((25, 10)))
        f["data"].move("demo_1", "demo_10")
    back = read_demonstrations(path, panda_env)
    assert [b.seed for b in back] == [3, 4] and not any(b.terminated for b in back)


def test_read_refuses_a_file_that_does_not_fit(panda_env, panda_episodes, tmp_path):
    path = write_demonstrations(tmp_path / "d.hdf5", panda_episodes, panda_env)
    with h5py.File(path, "a") as f:
        del f["data"]["demo_0"]["obs"]["cube_pos"]
    with pytest.raises(ValueError, match="cube_pos"):
        read_demonstrations(path, panda_env)
    torque = gym.make("sb3_hier/PandaLift-v0", controller="JOINT_TORQUE", horizon=25)
    good = write_demonstrations(tmp_path / "e.hdf5", panda_episodes, panda_env)
    with pytest.raises(ValueError, match="actions of shape"):
        read_demonstrations(good, torque)
    with pytest.raises(FileNotFoundError):
        read_demonstrations(tmp_path / "missing.hdf5", panda_env)


def test_flat_key_for_envs_without_robosuite_observables(maze_env, tmp_path):
    episodes = maze_episodes(maze_env)
    path = write_demonstrations(tmp_path / "m.hdf5", episodes, maze_env)
    with h5py.File(path) as f:
        assert list(f["data/demo_0/obs"].keys()) == ["flat"]
    back = read_demonstrations(path, maze_env, max_episodes=2)
    assert len(back) == 2 and np.array_equal(back[1].observations, episodes[1].observations)


# ---------------------------------------------------------------- the buffers
def test_flat_sac_buffer_holds_the_recorded_transitions(maze_env, tiny_kwargs):
    episodes = maze_episodes(maze_env)
    model = SAC("MlpPolicy", maze_env, buffer_size=500, policy_kwargs=tiny_kwargs["policy_kwargs"])
    n = load_demonstrations(model, episodes, demo_fraction=0.25)
    assert n == sum(len(e) for e in episodes) == model.replay_buffer.demos.size()
    assert isinstance(model.replay_buffer, DemoReplayBuffer) and model.replay_buffer.size() == 0
    d, e = model.replay_buffer.demos, episodes[1]
    row = len(episodes[0]) + 4  # step 4 of the second episode
    assert np.array_equal(d.observations[row, 0], e.observations[4])
    assert np.array_equal(d.next_observations[row, 0], e.observations[5])
    assert np.allclose(d.actions[row, 0], model.policy.scale_action(e.actions[4]))
    assert d.rewards[row, 0] == e.rewards[4]
    last = len(episodes[0]) + len(e) - 1  # the episode's time-limit end: done, but a timeout (bootstraps)
    assert d.dones[last, 0] == 1 and d.timeouts[last, 0] == 1 and d.dones[row, 0] == 0


def test_each_batch_holds_the_demo_share(maze_env):
    space = maze_env.observation_space
    buffer = DemoReplayBuffer(100, space, maze_env.action_space, device="cpu", demo_fraction=0.25)
    obs = np.zeros((1, 4), dtype=np.float32)
    for _ in range(50):  # online rows: reward 0
        buffer.add(obs, obs, np.zeros((1, 2)), np.zeros(1), np.zeros(1), [{}])
    assert buffer.sample(64).rewards.shape == (64, 1)  # no demos: the plain buffer's batch
    demo = np.ones((30, 4), dtype=np.float32)
    buffer.add_demonstrations(demo, demo, np.zeros((30, 2)), np.full(30, 7.0), np.zeros(30), np.zeros(30))
    batch = buffer.sample(64)
    assert batch.rewards.shape == (64, 1)
    assert int((batch.rewards == 7.0).sum()) == 16 and bool((batch.rewards[48:] == 7.0).all())
    assert demo_rows(0.5, 10, n_demos=5, n_online=0) == 10  # before any online data: all demos
    assert demo_rows(0.5, 10, n_demos=0, n_online=5) == 0
    with pytest.raises(ValueError, match="demo_fraction"):
        DemoReplayBuffer(100, space, maze_env.action_space, demo_fraction=1.0)


def test_conversion_keeps_online_rows_and_refuses_other_buffers(maze_env):
    model = SAC("MlpPolicy", maze_env, buffer_size=200, learning_starts=10, policy_kwargs={"net_arch": [8]})
    model.learn(30)
    before = model.replay_buffer.observations.copy()
    load_demonstrations(model, maze_episodes(maze_env, 1))
    assert model.replay_buffer.size() == 30 and np.array_equal(model.replay_buffer.observations, before)
    with pytest.raises(TypeError, match="DictReplayBuffer"):
        from stable_baselines3.common.buffers import DictReplayBuffer

        buf = DictReplayBuffer(10, gym.spaces.Dict({"a": maze_env.observation_space}), maze_env.action_space)
        DemoReplayBuffer.from_buffer(buf, 0.2)


def test_hierarchy_gets_hindsight_windows_and_worker_transitions(maze_env, tiny_kwargs):
    episodes = maze_episodes(maze_env, 2)  # 23 steps each: windows of 5, 5, 5, 5, 3
    model = HierarchicalSAC("MlpPolicy", maze_env, **tiny_kwargs)
    dims, half = model.goal_box.dims, model.goal_box.half_range
    assert model.manager_period == 5
    load_demonstrations(model, episodes, demo_fraction=0.5)
    manager = model.manager_buffer.demos
    assert manager.size() == 2 * 5 and model.manager_buffer.size() == 0
    e, s = episodes[0], episodes[0].observations
    # window 4 of episode 0 (steps 20..22, cut by the time limit): hindsight goal, summed scaled rewards
    w = 4
    assert manager.segment_lengths[w] == 3
    assert np.allclose(manager.goals[w], np.clip(s[23, dims] - s[20, dims], -half, half))
    assert np.isclose(manager.rewards[w], model.manager_config.reward_scale * e.rewards[20:23].sum(), atol=1e-5)
    assert np.array_equal(manager.observations[w], s[20]) and np.array_equal(manager.next_observations[w], s[23])
    assert manager.timeouts[w] == 1 and manager.dones[w] == 1
    assert np.allclose(manager.segment_actions[w, :3], model.policy.scale_action(e.actions[20:23]))
    # the worker's transition at step 7 (window 1, second step): goal moved once from the window's goal
    g5 = np.clip(s[10, dims] - s[5, dims], -half, half)
    g7 = goal_transition(s[5:6], g5[None], s[7:8], dims)[0]  # telescoped: g5 + s5 - s7
    worker = model.replay_buffer.demos
    assert np.allclose(worker.observations[7, 0], np.concatenate([s[7], g7]))
    reward = model.worker_config.intrinsic_reward_scale * intrinsic_reward(s[7:8], g7[None], s[8:9], dims)[0]
    assert np.isclose(worker.rewards[7, 0], reward, atol=1e-5)
    g8 = goal_transition(s[7:8], g7[None], s[8:9], dims)[0]
    assert np.allclose(worker.next_observations[7, 0], np.concatenate([s[8], g8]))


def test_manager_batches_hold_the_demo_share(maze_env, tiny_kwargs, monkeypatch):
    model = HierarchicalSAC("MlpPolicy", maze_env, **{**tiny_kwargs, "learning_starts": 30})
    load_demonstrations(model, maze_episodes(maze_env, 2), demo_fraction=0.25)
    model.learn(60)
    calls = []
    original = type(model)._sample_manager_rows

    def spy(self, buffer, n):
        calls.append((buffer is self.manager_buffer.demos, n))
        return original(self, buffer, n)

    monkeypatch.setattr(type(model), "_sample_manager_rows", spy)
    logs = model._manager_gradient_step()
    assert calls == [(False, 6), (True, 2)]  # batch 8: 6 online, round(0.25 * 8) = 2 demo windows
    assert np.isfinite(float(logs["critic_loss"]))


def test_demos_survive_save_load_and_a_larger_resumed_buffer(maze_env, tiny_kwargs, tmp_path):
    model = HierarchicalSAC("MlpPolicy", maze_env, **tiny_kwargs)
    load_demonstrations(model, maze_episodes(maze_env, 2), demo_fraction=0.3)
    model.learn(80)
    model.save_replay_buffer(tmp_path / "b.pkl")
    other = HierarchicalSAC("MlpPolicy", maze_env, **tiny_kwargs)
    other.load_replay_buffer(tmp_path / "b.pkl")
    assert other.replay_buffer.demos.size() == 46 and other.replay_buffer.demo_fraction == 0.3
    assert other.manager_buffer.demos.size() == 10 and other.manager_buffer.demo_fraction == 0.3
    grown = enlarged_replay_buffer(other.replay_buffer, 5_000)
    assert isinstance(grown, DemoReplayBuffer) and grown.buffer_size == 5_000
    assert grown.demos is other.replay_buffer.demos and grown.size() == 80


def test_load_twice_appends(maze_env, tiny_kwargs):
    model = HierarchicalDDPG("MlpPolicy", maze_env, **tiny_kwargs)
    load_demonstrations(model, maze_episodes(maze_env, 1))
    load_demonstrations(model, maze_episodes(maze_env, 2))
    assert model.replay_buffer.demos.size() == 23 * 3 and model.manager_buffer.demos.size() == 15
    links = model.manager_buffer.demos.next_rows(np.arange(15))
    assert links[5] == 6 and links[4] == -1  # second load's first episode links inside its own block


def test_load_refuses_bad_input(maze_env, tiny_kwargs):
    model = SAC("MlpPolicy", maze_env, buffer_size=100)
    with pytest.raises(ValueError, match="demo_fraction"):
        load_demonstrations(model, maze_episodes(maze_env, 1), demo_fraction=-0.1)
    bad = Episode(np.zeros((3, 5)), np.zeros((2, 2)), np.zeros(2))
    with pytest.raises(ValueError, match="observations"):
        load_demonstrations(model, [bad])
    with pytest.raises(ValueError, match="T >= 1"):
        Episode(np.zeros((3, 4)), np.zeros((3, 2)), np.zeros(3))
    auto = HierarchicalSAC("MlpPolicy", gym.make("sb3_hier/PointMass-v0"), goal_dims=[0, 1], goal_range="auto", **tiny_kwargs)
    if auto.goal_box.pending:
        with pytest.raises(ValueError, match="goal_range"):
            load_demonstrations(auto, collect_demonstrations(auto.env.envs[0], 1, expert=RandomExpert(maze_env)))


def test_settings_refuse_unknown_keys_and_bad_values():
    assert DemoSettings.from_value(None) is None
    assert DemoSettings.from_value({"episodes": 5, "bc_weight": 0.5}).callbacks()[0].weight == 0.5
    with pytest.raises(ValueError, match="allowed"):
        DemoSettings.from_value({"episode": 5})
    with pytest.raises(ValueError, match="episodes"):
        DemoSettings.from_value({"episodes": 0})
    with pytest.raises(ValueError, match="bc_weight"):
        DemoSettings.from_value({"bc_weight": -1})
    assert DemoSettings.from_value({"bc_weight": 1.0, "bc_q_filter": False}).callbacks()[0].q_filter is False
    with pytest.raises(ValueError, match="bc_q_filter"):
        DemoSettings.from_value({"bc_q_filter": "no"})
    with pytest.raises(ValueError, match="action_margin"):
        DemoSettings.from_value({"action_margin": 1.5})


# ---------------------------------------------------------------- behaviour cloning
@pytest.mark.parametrize("cls", [SAC, TD3])
def test_behaviour_cloning_moves_the_actor_to_the_demo_actions(cls, maze_env):
    model = cls("MlpPolicy", maze_env, policy_kwargs={"net_arch": [32, 32]}, learning_rate=3e-3, seed=0)
    obs = th.as_tensor(np.random.default_rng(0).uniform(0, 3, size=(64, 4)), dtype=th.float32)
    target = th.full((64, 2), 0.6)
    first = behaviour_cloning_step(model.policy, obs, target, weight=1.0, q_filter=False)
    for _ in range(200):
        last = behaviour_cloning_step(model.policy, obs, target, weight=1.0, q_filter=False)
    assert first["bc_filter"] == 1.0 and last["bc_loss"] < 0.05 * first["bc_loss"]


def test_q_filter_keeps_only_rows_where_the_critic_prefers_the_demo(maze_env):
    model = SAC("MlpPolicy", maze_env, policy_kwargs={"net_arch": [16]}, seed=0)
    obs = th.zeros((10, 4))
    actions = th.zeros((10, 2))
    with th.no_grad():
        pi = model.policy._predict(obs, deterministic=True)
        q_demo = th.min(th.cat(model.critic(obs, actions), 1), 1).values
        q_pi = th.min(th.cat(model.critic(obs, pi), 1), 1).values
    logs = behaviour_cloning_step(model.policy, obs, actions, 1.0, q_filter=True)
    assert logs["bc_filter"] == pytest.approx(float((q_demo > q_pi).float().mean()))


def test_behaviour_cloning_callback_trains_both_levels(maze_env, tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", maze_env, **{**tiny_kwargs, "learning_starts": 30})
    with pytest.raises(ValueError, match="load_demonstrations"):
        model.learn(40, callback=BehaviourCloning(1.0))
    load_demonstrations(model, maze_episodes(maze_env, 2), demo_fraction=0.25)
    worker_before = [p.detach().clone() for p in model.policy.worker.actor.parameters()]
    manager_before = [p.detach().clone() for p in model.policy.manager.actor.parameters()]
    cb = BehaviourCloning(1.0, q_filter=False)
    model.learn(120, callback=cb)
    # the manager cloned once per update up to the last round (whose updates follow the last rollout end)
    assert 0 < cb._manager_updates_seen <= model._n_manager_updates <= cb._manager_updates_seen + 1
    changed = [not th.equal(a, b) for a, b in zip(worker_before, model.policy.worker.actor.parameters())]
    assert any(changed)
    assert any(not th.equal(a, b) for a, b in zip(manager_before, model.policy.manager.actor.parameters()))
    with pytest.raises(ValueError, match="weight"):
        BehaviourCloning(0.0)


def test_behaviour_cloning_leaves_a_kept_worker_as_it_is(maze_env, tiny_kwargs):
    kwargs = {**tiny_kwargs, "learning_starts": 30, "worker_kwargs": {"trainable": False}}
    model = HierarchicalSAC("MlpPolicy", maze_env, **kwargs)
    load_demonstrations(model, maze_episodes(maze_env, 2), demo_fraction=0.25)
    worker_before = {k: v.clone() for k, v in model.policy.worker.state_dict().items()}
    manager_before = [p.detach().clone() for p in model.policy.manager.actor.parameters()]
    model.learn(120, callback=BehaviourCloning(1.0, q_filter=False))
    for name, tensor in model.policy.worker.state_dict().items():
        th.testing.assert_close(tensor, worker_before[name], msg=name)
    assert any(not th.equal(a, b) for a, b in zip(manager_before, model.policy.manager.actor.parameters()))


def test_plain_replay_buffer_is_untouched_without_demos(maze_env):
    model = SAC("MlpPolicy", maze_env, buffer_size=100)
    assert type(model.replay_buffer) is ReplayBuffer


# ---------------------------------------------------------------- the command line and the run config
def test_cli_collect_and_info(tmp_path, capsys):
    from sb3_hier.__main__ import main

    path = tmp_path / "demos.hdf5"
    args = ["--env", "sb3_hier/PandaLift-v0", "--algo", "sac", "--env-kwarg", "horizon=25"]
    assert main(["demos", "collect", str(path), "--episodes", "2", "--action-noise", "0.05", *args]) == 0
    recorded = json.loads(capsys.readouterr().out)
    assert recorded["episodes"] == 2 and recorded["transitions"] == 50
    with h5py.File(path) as f:  # the entry's env kwargs (OSC_POSITION: 4-D actions) and the override
        assert f["data/demo_0/actions"].shape == (25, 4)
        assert json.loads(f["data"].attrs["env_args"])["env_kwargs"]["horizon"] == 25
    assert main(["demos", "info", str(path), *args]) == 0
    assert json.loads(capsys.readouterr().out)["episodes"] == 2
    # without --env, info reads the file against the env and kwargs it was recorded with (4-D OSC actions, 25 steps)
    assert main(["demos", "info", str(path)]) == 0
    assert json.loads(capsys.readouterr().out)["transitions"] == 50
    for missing, message in ((args, "--episodes"), (["--episodes", "2"], "--env ENV is required")):
        with pytest.raises(SystemExit) as stop:  # a user error, exit code 2
            main(["demos", "collect", str(path), *missing])
        assert stop.value.code == 2 and message in capsys.readouterr().err
    bare = tmp_path / "robomimic.hdf5"  # a dataset that names its robosuite env only
    with h5py.File(bare, "w") as f:
        f.create_group("data").attrs["env_args"] = json.dumps({"env_name": "Lift", "type": 1, "env_kwargs": {}})
    with pytest.raises(SystemExit) as stop:
        main(["demos", "info", str(bare)])
    assert stop.value.code == 2 and "names no gymnasium env id; pass --env ENV" in capsys.readouterr().err


def test_train_records_loads_and_resumes_with_demonstrations(tmp_path):
    from sb3_hier.experiments.train import train

    out = tmp_path / "run"
    common = dict(
        algo="hsac",
        env="sb3_hier/PandaLift-v0",
        out=out,
        env_kwargs={"horizon": 25},
        hparams=[
            "learning_starts=50",
            "batch_size=16",
            "policy_kwargs=dict(net_arch=[16])",
            "demonstrations=dict(episodes=2, demo_fraction=0.5, bc_weight=0.5)",
        ],
        eval_freq=100,
        eval_episodes=1,
        progress_bar=False,
    )
    first = train(timesteps=100, **common)
    meta = json.loads((out / "run.json").read_text())
    assert meta["demonstrations"]["loaded_transitions"] == 50 and (out / "demonstrations.hdf5").is_file()
    assert first.model.replay_buffer.demos.size() == 50 and first.model.manager_buffer.demos.size() == 6
    stamp = (out / "demonstrations.hdf5").stat().st_mtime_ns
    second = train(timesteps=200, **common)  # resumes: the checkpointed buffers hold the demos, none loaded again
    assert second.model.replay_buffer.demos.size() == 50 and second.model.manager_buffer.demos.size() == 6
    assert (out / "demonstrations.hdf5").stat().st_mtime_ns == stamp
    assert json.loads((out / "run.json").read_text())["demonstrations"]["loaded_transitions"] == 50


def test_train_refuses_a_bad_demonstrations_entry(tmp_path):
    from sb3_hier.experiments.config import ConfigError
    from sb3_hier.experiments.train import train

    with pytest.raises(ConfigError, match="allowed"):
        train("sac", "sb3_hier/PandaLift-v0", out=tmp_path, timesteps=10, hparams=["demonstrations=dict(n=3)"])


def test_action_margin_keeps_demo_actions_and_goals_inside_the_bounds(maze_env, tiny_kwargs):
    episodes = maze_episodes(maze_env, 1)
    episodes[0].actions[:5] = 1.0  # on the bound, as the expert's gripper command is
    flat = SAC("MlpPolicy", maze_env, buffer_size=100)
    load_demonstrations(flat, episodes, action_margin=0.05)
    assert np.isclose(flat.replay_buffer.demos.actions[:23].max(), 0.95)
    model = HierarchicalSAC("MlpPolicy", maze_env, **tiny_kwargs)
    load_demonstrations(model, episodes, action_margin=0.05)
    half = model.goal_box.half_range
    assert np.all(np.abs(model.manager_buffer.demos.goals[:5]) <= 0.95 * half + 1e-6)
    assert model.replay_buffer.demos.actions[:23].max() <= 0.95 + 1e-6
    with pytest.raises(ValueError, match="action_margin"):
        load_demonstrations(flat, episodes, action_margin=1.0)
