"""HierarchicalSAC / HierarchicalDDPG inside SB3: run, save/load, buffers, vector envs, callbacks, logging, errors."""

import dataclasses
import re

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.config import ManagerConfig, WorkerConfig
from sb3_hier.common.goals import GoalBox, intrinsic_reward
from sb3_hier.common.hierarchy import HierarchicalOffPolicyAlgorithm
from sb3_hier.common.overlap import CoreSharing, answered_probe
from sb3_hier.envs.point import PointMassEnv

ALGOS = [HierarchicalSAC, HierarchicalDDPG]
ENV_ID = "sb3_hier/PointMass-v0"


def _dense_env(horizon=60):
    return PointMassEnv(reward_type="dense", horizon=horizon)


@pytest.mark.parametrize("algo", ALGOS)
def test_run(algo, tiny_kwargs):
    model = algo("MlpPolicy", ENV_ID, **tiny_kwargs)
    model.learn(300)
    assert model.num_timesteps == 300
    assert model.manager_buffer.size() > 0 and model.replay_buffer.size() == 300
    assert model._n_manager_updates > 0 and model._n_updates > 0


def test_defaults_are_table_1_except_the_measured_manager_settings():
    model = HierarchicalSAC("MlpPolicy", ENV_ID)
    assert (model.learning_rate, model.batch_size, model.buffer_size) == (3e-4, 256, 1_000_000)
    manager, worker = model.manager_config, model.worker_config
    assert (manager.batch_size, manager.buffer_size) == (128, 200_000)
    assert model.manager_buffer.buffer_size == 200_000
    assert model.gamma == manager.gamma == 0.99 and model.tau == manager.tau == 0.005
    assert model.manager_period == 10
    assert float(model.policy.worker_ent_coef.value()) == pytest.approx(0.2)
    assert not model.policy.worker_ent_coef.learned
    assert model.policy.worker.actor.optimizer.param_groups[0]["lr"] == 3e-4
    assert model.policy.net_arch == [256, 256]
    # the departures from Table 1 / HIRO, each measured in docs/benchmarks.md section 2
    assert manager.learning_rate == 3e-4 and model.policy.manager.actor.optimizer.param_groups[0]["lr"] == 3e-4
    assert manager.gradient_steps == 1
    assert model.policy.manager_ent_coef.optimizer.param_groups[0]["lr"] == 3e-3
    assert model.policy.manager_ent_coef.target_entropy == 0.0
    assert float(model.policy.manager_ent_coef.value()) == pytest.approx(0.1) and model.policy.manager_ent_coef.learned
    assert manager.reward_scale == 0.1 and manager.relabel and manager.relabel_samples == 8
    assert manager.relabel_threshold is None and not manager.sliding_windows and manager.random_subgoal_steps == 0
    assert worker.bootstraps_through_termination
    assert (worker.intrinsic_reward_scale, worker.env_reward_weight, worker.hindsight_fraction) == (1.0, 0.0, 0.0)
    assert worker.subgoal_tolerance is None and model.subgoal_tolerance() == pytest.approx(0.1 * np.sqrt(8.0))
    # the user's (absent) dicts are kept as given; the checked options are the dataclasses' defaults
    assert model.manager_kwargs is None and model.worker_kwargs is None
    # hindsight at both levels is "auto": on for GoalEnvs only, so off on this Box env
    assert manager.relabel == "hiro" and manager.her_kwargs == "auto" and model.her_options is None
    assert not model.is_goal_env and WorkerConfig().hindsight_fraction == "auto"
    assert manager == ManagerConfig() and worker == WorkerConfig(hindsight_fraction=0.0)
    # goal_dims/goal_range="auto" read the point-mass env's spec
    assert model.goal_dims.tolist() == [0, 1] and model.goal_range.tolist() == [2.0, 2.0]


def test_table1_config_restores_the_seed_settings():
    from pathlib import Path

    from sb3_hier.experiments.config import load_config, resolve

    table1 = Path(__file__).resolve().parents[1] / "zoo_configs" / "table1" / "hsac.yml"
    kwargs, _ = resolve("hsac", load_config("hsac", "sb3_hier/PointUMaze-v0", table1))
    kwargs["policy_kwargs"] = {"net_arch": [16]}
    model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointUMaze-v0", **kwargs)
    assert model.manager_config.learning_rate == 1e-4 and model.manager_config.gradient_steps == -1
    assert model.policy.manager.actor.optimizer.param_groups[0]["lr"] == 1e-4
    assert model.policy.manager_ent_coef.optimizer.param_groups[0]["lr"] == 1e-4
    assert model.policy.manager_ent_coef.target_entropy == -2.0
    assert not model.worker_config.bootstraps_through_termination
    assert model.goal_range.tolist() == [3.0, 3.0]


def test_worker_transitions_carry_the_intrinsic_reward_and_goal_transition(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", _dense_env(), **{**tiny_kwargs, "learning_starts": 1000})
    model.learn(120)
    rb = model.replay_buffer
    n = rb.size()
    obs, next_obs = rb.observations[:n, 0], rb.next_observations[:n, 0]
    s, g = obs[:, :6], obs[:, 6:]
    s2, g2 = next_obs[:, :6], next_obs[:, 6:]
    dims = np.array([0, 1])
    # r = −‖s + g − s'‖ on the goal dims, and the stored next goal is s + g − s'
    np.testing.assert_allclose(rb.rewards[:n, 0], intrinsic_reward(s, g, s2, dims), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(g2, s[:, dims] + g - s2[:, dims], rtol=1e-5, atol=1e-5)


def test_manager_transitions_sum_scaled_env_rewards_over_c_steps(tiny_kwargs):
    env = _dense_env(horizon=23)  # 23 = 4 × 5 + 3: every episode ends with a short segment
    manager_kwargs = {**tiny_kwargs["manager_kwargs"], "reward_scale": 0.5}
    model = HierarchicalSAC("MlpPolicy", env, **{**tiny_kwargs, "learning_starts": 1000, "manager_kwargs": manager_kwargs})
    model.learn(46)
    mb = model.manager_buffer
    assert mb.size() == 10  # two episodes of 4 full + 1 short segment
    assert mb.segment_lengths[:5].tolist() == [5, 5, 5, 5, 3]
    assert mb.timeouts[4] == 1.0 and mb.timeouts[:4].sum() == 0
    # dense reward = −distance / arena each step: recompute it from the stored segment states
    for row in range(4):
        states = np.concatenate([mb.segment_observations[row, 1:], mb.next_observations[row][None]])
        rewards = -np.linalg.norm(states[:, :2] - states[:, 4:6], axis=1) / env.arena
        assert mb.rewards[row] == pytest.approx(0.5 * rewards.sum(), rel=1e-4)
    # consecutive segments chain: each starts where the previous ended
    np.testing.assert_allclose(mb.observations[1], mb.next_observations[0])


def test_goal_is_constant_within_a_segment_in_absolute_terms(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", _dense_env(), **{**tiny_kwargs, "learning_starts": 1000})
    model.learn(40)
    rb = model.replay_buffer
    obs = rb.observations[:40, 0]
    target = obs[:, :2] + obs[:, 6:]  # s + g
    # within each segment of c = 5 steps s + g stays fixed; the manager changes it at the segment boundary
    for start in range(0, 40, 5):
        np.testing.assert_allclose(target[start : start + 5], np.repeat(target[start][None], 5, axis=0), atol=1e-5)
    assert not np.allclose(target[0], target[5])


@pytest.mark.parametrize("algo", ALGOS)
def test_save_load_identical_actions_and_parameters(algo, tiny_kwargs, tmp_path):
    kwargs = dict(tiny_kwargs)
    if algo is HierarchicalSAC:
        kwargs["ent_coef"] = "auto"
    model = algo("MlpPolicy", ENV_ID, **kwargs)
    model.learn(200)
    model.save(tmp_path / "model.zip")
    loaded = algo.load(tmp_path / "model.zip", env=make_vec_env(ENV_ID, n_envs=1))

    for (name, p), (_, q) in zip(model.policy.state_dict().items(), loaded.policy.state_dict().items()):
        assert th.equal(p, q), name
    for attr in model._get_torch_save_params()[0][1:]:
        a, b = _getattr(model, attr).state_dict(), _getattr(loaded, attr).state_dict()
        assert a["param_groups"] == b["param_groups"], attr
        for k in a["state"]:
            for key in a["state"][k]:
                assert th.equal(a["state"][k][key], b["state"][k][key]), attr
    if algo is HierarchicalSAC:
        assert loaded.policy.worker_ent_coef.learned
        assert th.equal(model.policy.worker_ent_coef.log_ent_coef, loaded.policy.worker_ent_coef.log_ent_coef)

    obs = np.stack([PointMassEnv().reset(seed=s)[0] for s in range(4)])
    a1, s1 = model.predict(obs, deterministic=True)
    a2, s2 = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(a1, a2)
    for _ in range(7):  # carry the state across a manager boundary
        a1, s1 = model.predict(obs, state=s1, deterministic=True)
        a2, s2 = loaded.predict(obs, state=s2, deterministic=True)
        np.testing.assert_array_equal(a1, a2)
    assert loaded.goal_dims.tolist() == [0, 1] and loaded.manager_period == model.manager_period


def _getattr(obj, dotted):
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


@pytest.mark.parametrize("algo", ALGOS)
def test_replay_buffers_save_load_then_continue(algo, tiny_kwargs, tmp_path):
    model = algo("MlpPolicy", ENV_ID, **tiny_kwargs)
    model.learn(150)
    model.save(tmp_path / "m.zip")
    model.save_replay_buffer(tmp_path / "rb.pkl")
    loaded = algo.load(tmp_path / "m.zip", env=make_vec_env(ENV_ID, n_envs=1))
    loaded.load_replay_buffer(tmp_path / "rb.pkl")
    assert loaded.replay_buffer.size() == model.replay_buffer.size() == 150
    assert loaded.manager_buffer.size() == model.manager_buffer.size() > 0
    np.testing.assert_array_equal(loaded.manager_buffer.segment_actions, model.manager_buffer.segment_actions)
    n_manager = loaded.manager_buffer.size()
    loaded.learn(100, reset_num_timesteps=False)
    assert loaded.num_timesteps == 250
    assert loaded.replay_buffer.size() == 250 and loaded.manager_buffer.size() > n_manager


def test_load_replay_buffer_refuses_a_foreign_file(tiny_kwargs, tmp_path):
    from stable_baselines3.common.save_util import save_to_pkl

    model = HierarchicalSAC("MlpPolicy", ENV_ID, **tiny_kwargs)
    save_to_pkl(tmp_path / "x.pkl", model.replay_buffer)
    with pytest.raises(ValueError, match="replay buffer file"):
        model.load_replay_buffer(tmp_path / "x.pkl")


@pytest.mark.parametrize("algo", ALGOS)
def test_subproc_vec_env_with_independent_manager_clocks(algo, tiny_kwargs):
    # two envs whose episodes have different lengths, so segments end at different times
    env = SubprocVecEnv([lambda: _dense_env(horizon=17), lambda: _dense_env(horizon=23)])
    model = algo("MlpPolicy", env, **tiny_kwargs)
    mb = model.manager_buffer
    ended_envs = []  # row p of the manager buffer is the p-th segment ended
    end_segment = mb.end_segment
    mb.end_segment = lambda env_idx, *args, **kwargs: (ended_envs.append(env_idx), end_segment(env_idx, *args, **kwargs))[1]
    model.learn(200)
    rows = np.arange(mb.size())
    lengths = {e: mb.segment_lengths[rows[np.array(ended_envs) == e]].tolist() for e in (0, 1)}
    # env 0: 3 × 5 + 2 per episode, env 1: 4 × 5 + 3
    assert lengths[0][:4] == [5, 5, 5, 2]
    assert lengths[1][:5] == [5, 5, 5, 5, 3]
    assert model.num_timesteps == 200
    env.close()


def test_predict_state_manager_acts_every_c_steps(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", ENV_ID, **tiny_kwargs)
    env = PointMassEnv()
    obs, _ = env.reset(seed=0)
    action, state = model.predict(obs)
    targets = [model.policy.subgoal_from_state(state)["target"][0]]
    for _ in range(11):
        obs, *_ = env.step(action)
        action, state = model.predict(obs, state=state, episode_start=np.array([False]))
        targets.append(model.policy.subgoal_from_state(state)["target"][0])
        assert action.shape == (2,)
    targets = np.array(targets)
    c = model.manager_period
    # the absolute target s + g is fixed inside a period and redrawn at steps 0, c, 2c
    assert np.allclose(targets[:c], targets[0], atol=1e-5)
    assert not np.allclose(targets[c], targets[0])
    # episode_start forces a new goal
    _, fresh = model.predict(obs, state=state, episode_start=np.array([True]))
    assert fresh[2][0] == 1


def test_evaluation_never_touches_training_goals(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", ENV_ID, **tiny_kwargs)
    model.learn(120)
    goals_before = model._goals.copy()
    needs_before = model._needs_goal.copy()
    pending_before = model.manager_buffer.pending_lengths()
    mean_reward, _ = evaluate_policy(model, make_vec_env(ENV_ID, n_envs=2), n_eval_episodes=2)
    np.testing.assert_array_equal(goals_before, model._goals)
    np.testing.assert_array_equal(needs_before, model._needs_goal)
    np.testing.assert_array_equal(pending_before, model.manager_buffer.pending_lengths())
    assert np.isfinite(mean_reward)


def test_eval_and_checkpoint_callbacks(tiny_kwargs, tmp_path):
    eval_cb = EvalCallback(
        make_vec_env(ENV_ID, n_envs=1),
        eval_freq=100,
        n_eval_episodes=2,
        log_path=str(tmp_path / "eval"),
        best_model_save_path=str(tmp_path / "best"),
    )
    ckpt = CheckpointCallback(save_freq=150, save_path=str(tmp_path / "ckpt"), save_replay_buffer=True)
    model = HierarchicalSAC("MlpPolicy", ENV_ID, **tiny_kwargs)
    model.learn(300, callback=[eval_cb, ckpt])
    assert (tmp_path / "eval" / "evaluations.npz").exists()
    assert (tmp_path / "best" / "best_model.zip").exists()
    assert (tmp_path / "ckpt" / "rl_model_300_steps.zip").exists()
    rb = tmp_path / "ckpt" / "rl_model_replay_buffer_300_steps.pkl"
    assert rb.exists()
    restored = HierarchicalSAC.load(tmp_path / "ckpt" / "rl_model_300_steps.zip", env=make_vec_env(ENV_ID, n_envs=1))
    restored.load_replay_buffer(rb)
    # SB3 calls callbacks right after env.step, before the transition is stored: the checkpoint holds 299 steps
    assert restored.replay_buffer.size() == 299
    assert model.manager_buffer.size() - 1 <= restored.manager_buffer.size() <= model.manager_buffer.size()


def test_logging_keys(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", ENV_ID, ent_coef="auto", **tiny_kwargs)
    logger = configure(None, [])
    model.set_logger(logger)
    recorded = {}
    original_dump = logger.dump

    remaining_at_dump = []

    def capture(step=0):
        recorded.update(logger.name_to_value)
        if "rollout/subgoal_remaining" in logger.name_to_value:
            remaining_at_dump.append(float(np.mean(list(model._subgoal_remaining_buffer))))
        original_dump(step)

    logger.dump = capture
    model.learn(450, log_interval=1)
    for key in (
        "train/worker_actor_loss",
        "train/worker_critic_loss",
        "train/worker_ent_coef",
        "train/worker_ent_coef_loss",
        "train/manager_actor_loss",
        "train/manager_critic_loss",
        "train/manager_ent_coef",
        "rollout/relabel_rate",
        "rollout/subgoal_reached",
        "rollout/subgoal_remaining",
    ):
        assert key in recorded, key
    assert 0.0 <= recorded["rollout/relabel_rate"] <= 1.0
    assert 0.0 <= recorded["rollout/subgoal_reached"] <= 1.0
    # the logged health signal is the mean of the window at the time of the dump
    assert recorded["rollout/subgoal_remaining"] == pytest.approx(remaining_at_dump[-1])


def test_progress_bar(tiny_kwargs):
    pytest.importorskip("tqdm")
    pytest.importorskip("rich")
    from stable_baselines3.common.callbacks import ProgressBarCallback

    seen = []
    original = ProgressBarCallback._on_step

    def spy(self):
        seen.append(self.pbar.n)
        return original(self)

    ProgressBarCallback._on_step = spy
    try:
        model = HierarchicalSAC("MlpPolicy", ENV_ID, **tiny_kwargs).learn(60, progress_bar=True)
    finally:
        ProgressBarCallback._on_step = original
    # the bar was driven once per env step and the run completed
    assert len(seen) == 60 and model.num_timesteps == 60


def test_seeded_runs_are_reproducible(tiny_kwargs):
    a = HierarchicalSAC("MlpPolicy", ENV_ID, **tiny_kwargs).learn(150)
    b = HierarchicalSAC("MlpPolicy", ENV_ID, **tiny_kwargs).learn(150)
    np.testing.assert_array_equal(a.manager_buffer.goals, b.manager_buffer.goals)
    for p, q in zip(a.policy.parameters(), b.policy.parameters()):
        assert th.equal(p, q)


# ---------------------------------------------------------------------- bad input, named at construction
@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        ({"goal_dims": []}, ValueError, "goal_dims"),
        ({"goal_dims": [0, 6]}, ValueError, "goal_dims"),
        ({"goal_dims": [0, 1], "goal_range": [1.0]}, ValueError, "goal_range"),
        ({"goal_dims": [0, 1], "goal_range": [1.0, -2.0]}, ValueError, "goal_range"),
        ({"goal_dims": [0, 1], "goal_range": [1.0, float("nan")]}, ValueError, "goal_range"),
        ({"goal_dims": [0, 1], "goal_range": float("inf")}, ValueError, "goal_range"),
        ({"manager_period": 0}, ValueError, "manager_period"),
        ({"manager_period": 2.5}, TypeError, "manager_period"),
        ({"manager_kwargs": {"batch_size": 0}}, ValueError, r"manager_kwargs\['batch_size'\]=0: must be an integer >= 1"),
        ({"manager_kwargs": {"buffer_size": 0}}, ValueError, r"manager_kwargs\['buffer_size'\]=0"),
        ({"manager_kwargs": {"gradient_steps": -2}}, ValueError, r"manager_kwargs\['gradient_steps'\]=-2: must be .*-1"),
        ({"manager_kwargs": {"gradient_steps": 1.5}}, TypeError, r"manager_kwargs\['gradient_steps'\]=1.5"),
        ({"manager_kwargs": {"gamma": 1.5}}, ValueError, r"manager_kwargs\['gamma'\]=1.5"),
        ({"manager_kwargs": {"learning_rate": 0.0}}, ValueError, r"manager_kwargs\['learning_rate'\]=0.0"),
        ({"manager_kwargs": {"ent_coef": "sometimes"}}, ValueError, r"manager_kwargs\['ent_coef'\]='sometimes'"),
        ({"manager_kwargs": {"sliding_windows": 1}}, TypeError, r"manager_kwargs\['sliding_windows'\]=1: must be True"),
        ({"manager_kwargs": {"relabel": "yes"}}, ValueError, r"manager_kwargs\['relabel'\]='yes': must be 'hiro'.*'hac'"),
        ({"manager_kwargs": {"relabel": 1}}, TypeError, r"manager_kwargs\['relabel'\]=1"),
        ({"manager_kwargs": {"relabel_samples": -1}}, ValueError, r"manager_kwargs\['relabel_samples'\]=-1"),
        ({"manager_kwargs": {"relabel_threshold": float("nan")}}, ValueError, r"manager_kwargs\['relabel_threshold'\]"),
        ({"ent_coef": -0.1}, ValueError, "ent_coef"),
        ({"worker_kwargs": {"subgoal_tolerance": 0.0}}, ValueError, r"worker_kwargs\['subgoal_tolerance'\]=0.0"),
        ({"worker_kwargs": {"hindsight_fraction": 1.0}}, ValueError, r"worker_kwargs\['hindsight_fraction'\]=1.0"),
        ({"worker_kwargs": {"intrinsic_reward_scale": -1.0}}, ValueError, r"worker_kwargs\['intrinsic_reward_scale'\]"),
        ({"worker_kwargs": {"bootstraps_through_termination": 0}}, TypeError, "bootstraps_through_termination"),
        ({"policy_kwargs": {"goal_box": None}}, ValueError, r"policy_kwargs\['goal_box'\] is set by the algorithm"),
        ({"policy_kwargs": {"manager_period": 3}}, ValueError, r"policy_kwargs\['manager_period'\] is set by the algo"),
        (
            {"policy_kwargs": {"goal_dims": [0]}},
            ValueError,
            r"policy_kwargs\[.goal_dims.\] is set by the algorithm: pass goal_dims=",
        ),
        # what a zip of before the regrouping carried in policy_kwargs is refused, not silently taken
        (
            {"policy_kwargs": {"manager_target_entropy": -2.0}},
            ValueError,
            "manager_target_entropy.* set by the algorithm",
        ),  # not a policy argument (any more)
    ],
)
def test_bad_configuration_is_named(kwargs, error, words):
    with pytest.raises(error, match=words):
        HierarchicalSAC("MlpPolicy", ENV_ID, **kwargs)


@pytest.mark.parametrize("algo", ALGOS)
@pytest.mark.parametrize("argument, config", [("manager_kwargs", ManagerConfig), ("worker_kwargs", WorkerConfig)])
def test_an_unknown_level_option_is_refused_with_the_allowed_keys(algo, argument, config):
    allowed = [field.name for field in dataclasses.fields(config)]
    with pytest.raises(ValueError, match=rf"{argument}: unknown option\(s\) \['gama'\]") as info:
        algo("MlpPolicy", ENV_ID, **{argument: {"gama": 0.9}})
    assert f"allowed: {allowed}" in str(info.value)
    # the flat names of before the regrouping are unknown keys too, listed with the others (sorted)
    with pytest.raises(ValueError, match=rf"\['manager_gamma', 'relabel_max_age'\]; allowed: {re.escape(str(allowed))}"):
        algo("MlpPolicy", ENV_ID, **{argument: {"relabel_max_age": 10, "manager_gamma": 0.9}})


@pytest.mark.parametrize("argument", ["manager_kwargs", "worker_kwargs"])
@pytest.mark.parametrize("value", [[("gamma", 0.9)], "gamma=0.9", 0.9])
def test_a_level_option_set_that_is_not_a_dict_is_refused(argument, value):
    with pytest.raises(TypeError, match=rf"{argument}=.*: must be a dict \(or None\)"):
        HierarchicalSAC("MlpPolicy", ENV_ID, **{argument: value})


@pytest.mark.parametrize("old, new", [("manager_kwargs", "manager_net_kwargs"), ("worker_kwargs", "worker_net_kwargs")])
def test_the_old_per_level_policy_kwargs_are_refused_naming_the_new_ones(old, new):
    with pytest.raises(ValueError, match=rf"policy_kwargs\['{old}'\]: .*policy_kwargs\['{new}'\]"):
        HierarchicalSAC("MlpPolicy", ENV_ID, policy_kwargs={old: {"net_arch": [8]}})


def test_per_level_network_overrides_reach_their_level_only(tiny_kwargs):
    policy_kwargs = {"net_arch": [16, 16], "manager_net_kwargs": {"net_arch": [8]}, "worker_net_kwargs": {"net_arch": [12]}}
    model = HierarchicalSAC("MlpPolicy", ENV_ID, **{**tiny_kwargs, "policy_kwargs": policy_kwargs})
    widths = {
        level: [m.out_features for m in getattr(model.policy, level).actor.latent_pi if isinstance(m, th.nn.Linear)]
        for level in ("manager", "worker")
    }
    assert widths == {"manager": [8], "worker": [12]}
    plain = HierarchicalSAC("MlpPolicy", ENV_ID, **tiny_kwargs)
    assert [m.out_features for m in plain.policy.manager.actor.latent_pi if isinstance(m, th.nn.Linear)] == [16, 16]


@pytest.mark.parametrize("algo", ALGOS)
def test_level_options_round_trip_through_save_and_load(algo, tiny_kwargs, tmp_path):
    manager_kwargs = {
        **tiny_kwargs["manager_kwargs"],
        "learning_rate": 1e-3,
        "gamma": 0.95,
        "tau": 0.05,
        "gradient_steps": -1,
        "sliding_windows": True,
        "ent_coef_max": 0.3,
        "reward_scale": 0.5,
        "relabel_samples": 4,
        "relabel_threshold": -3.0,
    }
    worker_kwargs = {"env_reward_weight": 0.5, "subgoal_tolerance": 0.25, "hindsight_fraction": 0.25}
    model = algo(
        "MlpPolicy",
        ENV_ID,
        manager_kwargs=manager_kwargs,
        worker_kwargs=worker_kwargs,
        **{k: v for k, v in tiny_kwargs.items() if k != "manager_kwargs"},
    )
    assert model.manager_config != ManagerConfig() and model.worker_config != WorkerConfig()
    model.learn(120)
    model.save(tmp_path / "m")
    loaded = algo.load(tmp_path / "m", env=make_vec_env(ENV_ID, n_envs=1))
    assert loaded.manager_config == model.manager_config == ManagerConfig.from_kwargs(manager_kwargs)
    assert loaded.worker_config == model.worker_config == WorkerConfig.from_kwargs(worker_kwargs)
    assert loaded.manager_kwargs == manager_kwargs and loaded.worker_kwargs == worker_kwargs
    # what the options set elsewhere follows them: the manager buffer, its optimizers, the logged tolerance
    assert loaded.manager_buffer.buffer_size == 500
    assert loaded.policy.manager.actor.optimizer.param_groups[0]["lr"] == 1e-3
    assert loaded.policy.manager_ent_coef.max_log_value == pytest.approx(np.log(0.3))
    assert loaded.subgoal_tolerance() == 0.25
    loaded.learn(60, reset_num_timesteps=False)  # and it trains on them
    assert loaded._n_manager_updates > model._n_manager_updates


@pytest.mark.parametrize("algo", ALGOS)
def test_the_algorithm_and_its_policy_share_one_goal_box(algo, tiny_kwargs, tmp_path):
    model = algo("MlpPolicy", ENV_ID, goal_dims=[0, 1], goal_range=[1.5, 0.5], **tiny_kwargs)
    box = model.goal_box
    assert isinstance(box, GoalBox) and model.policy.goal_box is box
    assert box.dims.tolist() == [0, 1] and box.half_range.tolist() == [1.5, 0.5] and not box.pending
    assert model.goal_dims is box.dims and model.goal_range is box.half_range
    # goal_dims and goal_range are views of the box, not settable copies
    with pytest.raises(AttributeError):
        model.goal_range = np.array([9.0, 9.0])
    # sub-goals are drawn in the box the policy reads
    goals = model.policy.manager_goal(th.zeros(64, 6)).detach()
    assert (goals.abs() <= th.tensor([1.5, 0.5])).all() and (goals[:, 0].abs() > 0.5).any()
    model.learn(60)
    model.save(tmp_path / "m")
    loaded = algo.load(tmp_path / "m", env=make_vec_env(ENV_ID, n_envs=1))
    assert isinstance(loaded.goal_box, GoalBox) and loaded.policy.goal_box is loaded.goal_box
    assert loaded.goal_box is not box
    assert loaded.goal_box.dims.tolist() == [0, 1] and loaded.goal_box.half_range.tolist() == [1.5, 0.5]
    # one object after load too: a range applied to the algorithm's box is what the policy acts with
    loaded.goal_box.set_half_range(np.array([0.25, 0.25]))
    assert loaded.policy.goal_range_t.tolist() == [0.25, 0.25]


def test_non_box_spaces_are_refused():
    import gymnasium as gym

    class DictObs(gym.Env):
        observation_space = spaces.Dict({"a": spaces.Box(-1, 1, shape=(2,))})
        action_space = spaces.Box(-1, 1, shape=(2,))

    class DiscreteAct(gym.Env):
        observation_space = spaces.Box(-1, 1, shape=(2,))
        action_space = spaces.Discrete(3)

    class NestedDictObs(DictObs):
        observation_space = spaces.Dict({"a": spaces.Dict({"b": spaces.Box(-1, 1, shape=(2,))})})

    # a Dict of Boxes is fine with MultiInputPolicy (tests/test_dict_obs.py); MlpPolicy points there, as in SB3
    with pytest.raises(ValueError, match="MultiInputPolicy"):
        HierarchicalSAC("MlpPolicy", DictObs(), goal_dims=[0], goal_range=1.0)
    with pytest.raises(TypeError, match="nested Dict"):
        HierarchicalSAC("MultiInputPolicy", NestedDictObs(), goal_dims=[0], goal_range=1.0)
    with pytest.raises((TypeError, AssertionError), match="Box"):
        HierarchicalSAC("MlpPolicy", DiscreteAct(), goal_dims=[0], goal_range=1.0)


def test_auto_goal_dims_without_spec_is_explained():
    import gymnasium as gym

    with pytest.raises(ValueError, match="goal_spec"):
        HierarchicalSAC("MlpPolicy", gym.make("Pendulum-v1"))
    # explicit dims work on any Box env
    HierarchicalSAC("MlpPolicy", gym.make("Pendulum-v1"), goal_dims=[0, 1], goal_range=0.5)


def test_vec_normalize_is_refused_with_a_reason(tiny_kwargs):
    env = VecNormalize(DummyVecEnv([PointMassEnv]))
    model = HierarchicalSAC("MlpPolicy", env, **tiny_kwargs)
    with pytest.raises(ValueError, match="VecNormalize"):
        model.learn(10)


def test_overlap_runs_the_same_updates_between_step_async_and_step_wait(tiny_kwargs, monkeypatch):
    calls = []

    class Recording(DummyVecEnv):
        def step_async(self, actions):
            calls.append("async")
            super().step_async(actions)

        def step_wait(self):
            calls.append("wait")
            return super().step_wait()

    plain = HierarchicalSAC("MlpPolicy", DummyVecEnv([_dense_env]), **tiny_kwargs).learn(200)
    model = HierarchicalSAC("MlpPolicy", Recording([_dense_env]), overlap_updates_with_env=True, **tiny_kwargs)
    original = HierarchicalOffPolicyAlgorithm.train

    def recorded_train(self, *args, **kwargs):
        if self is model:
            calls.append("train")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(HierarchicalOffPolicyAlgorithm, "train", recorded_train)
    model.learn(200)
    # the same number of worker and manager updates as without overlap
    assert model._n_updates == plain._n_updates and model._n_manager_updates == plain._n_manager_updates
    # every round of updates ran inside an env step (after step_async, before step_wait), except the flush at the end
    trains = [i for i, c in enumerate(calls) if c == "train"]
    assert len(trains) == model._n_updates
    for i in trains[:-1]:
        assert calls[i - 1] == "async" and calls[i + 1] == "wait"
    assert trains[-1] == len(calls) - 1
    # the update content is SB3's: with overlap, actions were chosen one update earlier, so data differ slightly,
    # but the first 50 warm-up transitions (random actions, same seed) are identical
    np.testing.assert_array_equal(plain.replay_buffer.observations[:50], model.replay_buffer.observations[:50])


def test_core_sharing_uses_one_thread_until_the_env_process_answers():
    threads = th.get_num_threads()
    answered = [False]
    network = th.nn.Sequential(th.nn.Linear(2, 2), th.nn.ReLU(), th.nn.Linear(2, 1))
    th.set_num_threads(2)
    try:
        with CoreSharing(lambda: answered[0], network) as sharing:
            assert th.get_num_threads() == 1  # the env process has the other core
            sharing.poll()
            assert th.get_num_threads() == 1  # still computing
            network(th.zeros(1, 2))  # the layers' forward hooks poll: nothing answered yet
            assert th.get_num_threads() == 1
            answered[0] = True
            network(th.zeros(1, 2))  # a forward pass notices the answer: both cores back to the update
            assert th.get_num_threads() == 2
        assert th.get_num_threads() == 2
        assert all(not layer._forward_hooks for layer in network if isinstance(layer, th.nn.Linear))  # hooks removed
        answered[0] = False
        with CoreSharing(lambda: answered[0], network):
            assert th.get_num_threads() == 1
        assert th.get_num_threads() == 2  # leaving the block before the answer gives the threads back
        assert all(not layer._forward_hooks for layer in network if isinstance(layer, th.nn.Linear))
        with CoreSharing(lambda: True, network):  # an env that answered before the round: nothing to share
            assert th.get_num_threads() == 2
            assert all(not layer._forward_hooks for layer in network if isinstance(layer, th.nn.Linear))
        th.set_num_threads(1)
        with CoreSharing(lambda: False, network):  # one thread to begin with: nothing to share either
            assert th.get_num_threads() == 1
        assert th.get_num_threads() == 1
    finally:
        th.set_num_threads(threads)


def test_overlap_with_subproc_env_shares_cores_and_restores_threads(tiny_kwargs, monkeypatch):
    seen = []
    original_poll = CoreSharing.poll

    def spy(self):
        seen.append(th.get_num_threads())
        return original_poll(self)

    monkeypatch.setattr(CoreSharing, "poll", spy)
    threads = th.get_num_threads()
    th.set_num_threads(2)
    try:
        env = SubprocVecEnv([_dense_env])
        model = HierarchicalSAC("MlpPolicy", env, overlap_updates_with_env=True, **tiny_kwargs)
        assert answered_probe(model.get_env()) is not None
        model.learn(120)
        assert th.get_num_threads() == 2  # every round gave its threads back
        env.close()
    finally:
        th.set_num_threads(threads)
    # polls happened inside rounds (the layers' forward hooks), each while the round had one thread, and the hooks
    # are gone once the rounds are over
    assert seen and set(seen) == {1}
    assert all(not m._forward_hooks for m in model.policy.modules() if isinstance(m, th.nn.Linear))
    assert answered_probe(DummyVecEnv([_dense_env])) is None


def test_overlap_costs_no_extra_pipe_round_trip_per_env_step(tiny_kwargs):
    # Each env step is one ("step", action) message per env process. Wrapping the env anew at every collect_rollouts
    # call asked each process for its render_mode too (VecEnv.__init__): two round trips per step instead of one.
    env = SubprocVecEnv([_dense_env, _dense_env])
    sent: list[str] = []
    for remote in env.remotes:
        original_send = remote.send
        remote.send = lambda data, send=original_send: (sent.append(data[0]), send(data))[1]
    try:
        model = HierarchicalSAC("MlpPolicy", env, overlap_updates_with_env=True, **tiny_kwargs)
        del sent[:]  # construction asks the processes for spaces and attributes
        n_steps = 60
        model.learn(n_steps * env.num_envs)
        assert sent.count("step") == n_steps * env.num_envs
        # the rest: the reset at the start of learn() and the one wrapper's render_mode query, whatever n_steps
        others = [command for command in sent if command != "step"]
        assert len(others) <= 2 * env.num_envs, others
        model.learn(n_steps * env.num_envs, reset_num_timesteps=False)  # a second learn() reuses the wrapper
        assert sent.count("get_attr") <= env.num_envs
    finally:
        env.close()


def test_overlapped_round_trains_on_one_thread_until_the_env_answers(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", _dense_env(), overlap_updates_with_env=True, **tiny_kwargs)
    model.learn(tiny_kwargs["learning_starts"] + 20)  # buffers filled, a round deferred
    threads_seen: list[int] = []
    original = model._worker_gradient_step

    def spy(batch, step):
        threads_seen.append(th.get_num_threads())
        return original(batch, step)

    model._worker_gradient_step = spy
    threads = th.get_num_threads()
    th.set_num_threads(2)
    try:
        # env still computing for the whole round: every step on one thread, both threads back afterwards
        model._pending_training = (2, tiny_kwargs["batch_size"])
        model.run_pending_training(lambda: False)
        assert threads_seen == [1, 1] and th.get_num_threads() == 2
        # env answers during the first step: the first poll takes the second thread back for the next step
        answers = iter([False, True])
        model._pending_training = (2, tiny_kwargs["batch_size"])
        model.run_pending_training(lambda: next(answers, True))
        assert threads_seen[2:] == [1, 2] and th.get_num_threads() == 2
        # no env process to share with (DummyVecEnv): the round keeps all threads
        model._pending_training = (1, tiny_kwargs["batch_size"])
        model.run_pending_training(None)
        assert threads_seen[4:] == [2]
    finally:
        th.set_num_threads(threads)


@pytest.mark.parametrize("algo", [HierarchicalSAC, HierarchicalDDPG])
def test_tensorboard_runs_are_named_after_the_algorithm_unless_named(algo, tiny_kwargs, tmp_path):
    model = algo("MlpPolicy", "sb3_hier/PointMass-v0", tensorboard_log=str(tmp_path), **tiny_kwargs)
    model.learn(60)
    model.learn(60, tb_log_name="mine", reset_num_timesteps=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([f"{algo.__name__}_1", "mine_0"])
