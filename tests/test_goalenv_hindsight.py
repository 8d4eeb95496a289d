"""Hindsight at both levels on GoalEnvs: HER on the manager's env goal (``manager_kwargs["her_kwargs"]``), worker
hindsight on by default, HAC's hindsight actions (``manager_kwargs["relabel"] = "hac"``).

Most checks run on :class:`StepCodedGoalEnv`, whose achieved goal names its episode and step, so every relabeled goal
tells where it was achieved and every recomputed reward can be rebuilt from the env's own log rather than from the
buffer's layout. One test runs the real gymnasium-robotics PointMaze.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.save_util import save_to_pkl
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import sb3_hier.common.hierarchy as hierarchy_module
from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.buffers import ManagerSegmentBuffer
from sb3_hier.common.her import GoalEnvLayout, HerOptions, relabel_env_goals
from sb3_hier.common.relabel import hindsight_action_goals
from sb3_hier.common.spaces import FlatObservation
from sb3_hier.experiments import config as cfg

ROOT = Path(__file__).resolve().parents[1]

HORIZON, C = 12, 5  # segments of 5, 5 and 2 steps per episode
KW = dict(
    policy_kwargs=dict(net_arch=[8]),
    learning_starts=30,
    batch_size=8,
    buffer_size=1_000,
    manager_kwargs={"batch_size": 20, "buffer_size": 200},
    manager_period=C,
    goal_range=1.0,
    seed=0,
)
# flat layout (keys sorted): achieved_goal 0-1, desired_goal 2-3, observation 4
ACHIEVED, DESIRED = np.array([0, 1]), np.array([2, 3])
REAL_GOAL = np.array([-1.0, 0.5])


class StepCodedDictEnv(gym.Env):
    """Dict observations whose ``achieved_goal`` is [100 × episode + t, x]: a goal read back names the episode and step.

    x moves with the action; ``desired_goal`` is always :data:`REAL_GOAL`; episodes are truncated after
    :data:`HORIZON` steps; no reward and no ``compute_reward``: not a GoalEnv. ``log[(episode, t)]`` keeps every
    achieved goal as float32 (what the buffers store).
    """

    def __init__(self) -> None:
        box = dict(low=-np.inf, high=np.inf, dtype=np.float64)
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(shape=(1,), **box),
                "achieved_goal": spaces.Box(shape=(2,), **box),
                "desired_goal": spaces.Box(shape=(2,), **box),
            }
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.episode, self.log, self.seen_infos = -1, {}, []

    def _obs(self) -> dict[str, np.ndarray]:
        achieved = np.array([100.0 * self.episode + self.t, self.x])
        self.log[(self.episode, self.t)] = achieved.astype(np.float32)
        return {"observation": np.array([float(self.t)]), "achieved_goal": achieved, "desired_goal": REAL_GOAL.copy()}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.episode, self.t, self.x = self.episode + 1, 0, 0.0
        return self._obs(), {}

    def step(self, action):
        self.t += 1
        self.x += 0.1 * float(np.clip(action, -1.0, 1.0)[0])
        obs = self._obs()
        info = {"code": (self.episode, self.t)}
        return obs, self._reward(obs, info), False, self.t >= HORIZON, info

    def _reward(self, obs, info) -> float:
        return 0.0


class StepCodedGoalEnv(StepCodedDictEnv):
    """A GoalEnv whose ``achieved_goal`` is [100 × episode + t, x]: a goal read back names the episode and step.

    ``compute_reward`` pays 1 when the step code matches (a goal reached exactly then) minus |x − x_goal|, so a sum
    over a window depends on every one of its steps; ``seen_infos`` keeps what it was given.
    """

    def _reward(self, obs, info) -> float:
        return float(self.compute_reward(obs["achieved_goal"], obs["desired_goal"], info))

    def compute_reward(self, achieved_goal, desired_goal, info):
        self.seen_infos.append(info)
        hit = np.abs(achieved_goal[..., 0] - desired_goal[..., 0]) < 0.5
        return hit.astype(np.float64) - np.abs(achieved_goal[..., 1] - desired_goal[..., 1])


NoRewardGoalEnv = StepCodedDictEnv


def code(goal: np.ndarray) -> tuple[int, int]:
    """(episode, step) of an achieved goal of :class:`StepCodedGoalEnv`."""
    value = int(round(float(goal[0])))
    return value // 100, value % 100


def trained(steps: int = 120, **overrides) -> tuple[HierarchicalSAC, StepCodedGoalEnv]:
    env = StepCodedGoalEnv()
    kwargs = {**KW, **overrides}
    return HierarchicalSAC("MultiInputPolicy", env, **kwargs).learn(steps), env


def drawn(model: HierarchicalSAC, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The rows and offsets ``_sample_manager_rows`` draws first after ``np.random.seed(seed)``."""
    np.random.seed(seed)
    if model.manager_config.sliding_windows:
        return model.manager_buffer.sample_window_starts(n)
    rows = model.manager_buffer.sample_rows(n)
    return rows, np.zeros_like(rows)


def relabeled(model: HierarchicalSAC, n: int, seed: int):
    """A manager batch of ``n`` (numpy), its rows and offsets, and how many rows HER relabeled."""
    buffer = model.manager_buffer
    rows, offsets = drawn(model, n, seed)
    if model.manager_config.sliding_windows:
        arrays = buffer.get_window_arrays(rows, offsets, model.goal_dims)
    else:
        arrays = buffer.get_arrays(rows)
    np.random.seed(seed + 1)
    out, n_her = relabel_env_goals(
        arrays, buffer, rows, offsets, model.her_options, model._goal_env_layout, model.manager_config.reward_scale
    )
    return arrays, out, rows, offsets, n_her


# ---------------------------------------------------------------------------------------------- detection, defaults
def test_a_goal_env_turns_hindsight_on_at_both_levels_by_default():
    model = HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), **KW)
    assert model.is_goal_env
    assert model.her_options == HerOptions(n_sampled_goal=4, goal_selection_strategy="future", copy_info_dict=False)
    assert model.her_options.her_ratio == pytest.approx(0.8)
    assert model.worker_config.hindsight_fraction == 0.5
    assert model.manager_config.her_kwargs == "auto" and model.manager_config.relabel == "hiro"
    np.testing.assert_array_equal(model._goal_env_layout.achieved, ACHIEVED)
    np.testing.assert_array_equal(model._goal_env_layout.desired, DESIRED)
    # sub-goals live in goal space: goal_dims="auto" is achieved_goal, goal_range="auto" is measured in the warm-up
    auto = HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), **{**KW, "goal_range": "auto"})
    np.testing.assert_array_equal(auto.goal_dims, ACHIEVED)
    assert auto.goal_box.pending and auto.learning_starts == 50 * C

    # Dict observations without compute_reward: no GoalEnv, nothing changes
    plain = HierarchicalSAC("MultiInputPolicy", NoRewardGoalEnv(), **KW)
    assert not plain.is_goal_env and plain.her_options is None and plain.worker_config.hindsight_fraction == 0.0
    # explicitly off
    off = HierarchicalSAC(
        "MultiInputPolicy",
        StepCodedGoalEnv(),
        **{**KW, "manager_kwargs": {"her_kwargs": None}, "worker_kwargs": {"hindsight_fraction": 0.0}},
    )
    assert off.is_goal_env and off.her_options is None and off.worker_config.hindsight_fraction == 0.0
    assert (
        HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), **{**KW, "manager_kwargs": {"her_kwargs": False}}).her_options
        is None
    )
    options = {"n_sampled_goal": 2, "goal_selection_strategy": "FINAL"}
    mine = HierarchicalDDPG("MultiInputPolicy", StepCodedGoalEnv(), **{**KW, "manager_kwargs": {"her_kwargs": options}})
    assert mine.her_options == HerOptions(2, "final", False) and mine.manager_kwargs == {"her_kwargs": options}


def test_goal_env_detection_goes_through_vec_envs():
    assert HierarchicalSAC("MultiInputPolicy", DummyVecEnv([StepCodedGoalEnv, StepCodedGoalEnv]), **KW).is_goal_env
    venv = SubprocVecEnv([StepCodedGoalEnv, NoRewardGoalEnv], start_method="fork")
    try:  # has_attr asks every sub-env: one without compute_reward makes it no GoalEnv
        assert not HierarchicalSAC("MultiInputPolicy", venv, **KW).is_goal_env
    finally:
        venv.close()
    venv = SubprocVecEnv([StepCodedGoalEnv], start_method="fork")
    try:
        model = HierarchicalSAC("MultiInputPolicy", venv, **KW).learn(40)  # compute_reward runs in the subprocess
        assert model.is_goal_env and model.logger.name_to_value["train/manager_her_rate"] > 0
    finally:
        venv.close()


@pytest.mark.parametrize(
    "manager_kwargs, error, words",
    [
        ({"her_kwargs": {"n_sampled_goal": 0}}, ValueError, r"manager_kwargs\['her_kwargs'\]\['n_sampled_goal'\]=0: .*>= 1"),
        (
            {"her_kwargs": {"goal_selection_strategy": "past"}},
            ValueError,
            r"\['goal_selection_strategy'\]='past': must be one of \['future', 'final', 'episode'\]",
        ),
        ({"her_kwargs": {"n_goals": 4}}, ValueError, r"her_kwargs'\]: unknown option\(s\) \['n_goals'\]; allowed: \['copy"),
        ({"her_kwargs": "on"}, ValueError, r"her_kwargs'\]='on': must be 'auto'.*None or False"),
        ({"her_kwargs": 4}, TypeError, r"her_kwargs'\]=4: must be 'auto', None, False or a dict"),
        ({"her_kwargs": {"copy_info_dict": 1}}, TypeError, r"\['copy_info_dict'\]=1: must be True or False"),
        ({"relabel": "hax"}, ValueError, r"manager_kwargs\['relabel'\]='hax': must be 'hiro' .*'hac' .*False"),
        ({"relabel": None}, TypeError, r"manager_kwargs\['relabel'\]=None: must be 'hiro'"),
    ],
)
def test_bad_options_are_refused_at_construction(manager_kwargs, error, words):
    with pytest.raises(error, match=words):
        HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), **{**KW, "manager_kwargs": manager_kwargs})


def test_options_that_need_a_goal_env_and_sb3_buffers_are_refused_by_name():
    with pytest.raises(
        ValueError, match=r"her_kwargs'\]=\{'n_sampled_goal': 4, .*\}: hindsight on the env goal needs a GoalEnv"
    ):
        HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", manager_kwargs={"her_kwargs": {"n_sampled_goal": 4}})
    with pytest.raises(ValueError, match="needs a GoalEnv"):
        HierarchicalSAC("MultiInputPolicy", NoRewardGoalEnv(), **{**KW, "manager_kwargs": {"her_kwargs": {}}})
    with pytest.raises(ValueError, match=r"replay_buffer_class=HerReplayBuffer: .*manager_kwargs\['her_kwargs'\]"):
        HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), replay_buffer_class=HerReplayBuffer, **KW)
    with pytest.raises(ValueError, match=r"overlap_updates_with_env=True with hindsight on the env goal"):
        HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), overlap_updates_with_env=True, **KW)
    off = {**KW, "manager_kwargs": {"her_kwargs": None}}
    assert HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), overlap_updates_with_env=True, **off).her_options is None
    with pytest.raises(TypeError, match=r"worker_kwargs\['hindsight_fraction'\]='on': must be a float in \[0, 1\) or 'auto'"):
        HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), **{**KW, "worker_kwargs": {"hindsight_fraction": "on"}})


# ---------------------------------------------------------------------------------------------- what HER computes
@pytest.mark.parametrize("sliding_windows", [False, True])
def test_relabeled_rewards_are_the_envs_compute_reward_summed_over_the_window(sliding_windows):
    manager_kwargs = {**KW["manager_kwargs"], "sliding_windows": sliding_windows}
    model, env = trained(150, manager_kwargs=manager_kwargs)
    scale = model.manager_config.reward_scale
    arrays, out, rows, offsets, n_her = relabeled(model, 40, seed=3)
    assert n_her == int(0.8 * 40) == 32  # SB3's her_ratio of the batch, the first rows
    assert np.all(out.observations[n_her:] == arrays.observations[n_her:])
    assert np.all(out.rewards[n_her:] == arrays.rewards[n_her:])
    hits = 0
    for i in range(n_her):
        goal = out.observations[i, DESIRED]
        np.testing.assert_array_equal(out.next_observations[i, DESIRED], goal)
        # all else of the transition is kept
        for name in ("goals", "dones", "segment_observations", "segment_actions", "segment_mask"):
            np.testing.assert_array_equal(getattr(out, name)[i], getattr(arrays, name)[i])
        np.testing.assert_array_equal(out.observations[i, ACHIEVED], arrays.observations[i, ACHIEVED])
        episode, t = code(arrays.observations[i, ACHIEVED])
        length = int(arrays.segment_mask[i].sum())
        # the reward the env pays for the relabeled goal, rebuilt from the env's log of achieved goals
        expected = sum(scale * float(env.compute_reward(env.log[(episode, t + s)], goal, {})) for s in range(1, length + 1))
        assert out.rewards[i] == pytest.approx(expected, rel=1e-5, abs=1e-5)
        hits += int(t < code(goal)[1] <= t + length)
    assert hits > 0  # some goals were reached inside their own window (paid the hit)
    # and the stored reward is the same sum for the env's real goal
    episode, t = code(arrays.observations[n_her, ACHIEVED])
    length = int(arrays.segment_mask[n_her].sum())
    real = sum(scale * float(env.compute_reward(env.log[(episode, t + s)], REAL_GOAL, {})) for s in range(1, length + 1))
    assert arrays.rewards[n_her] == pytest.approx(real, rel=1e-5, abs=1e-5)


def episode_ends(env: StepCodedGoalEnv) -> dict[int, int]:
    """The last step logged per episode."""
    ends: dict[int, int] = {}
    for episode, t in env.log:
        ends[episode] = max(ends.get(episode, 0), t)
    return ends


@pytest.mark.parametrize("sliding_windows", [False, True])
def test_future_goals_come_from_the_same_episode_at_or_after_the_transition(sliding_windows):
    model, env = trained(150, manager_kwargs={**KW["manager_kwargs"], "sliding_windows": sliding_windows})
    ends = episode_ends(env)
    later_segment = inside = 0
    for seed in range(5):
        arrays, out, _, _, n_her = relabeled(model, 40, seed)
        for i in range(n_her):
            episode, t = code(arrays.observations[i, ACHIEVED])
            goal_episode, tau = code(out.observations[i, DESIRED])
            length = int(arrays.segment_mask[i].sum())
            assert goal_episode == episode and t < tau <= ends[episode]
            np.testing.assert_array_equal(out.observations[i, DESIRED], env.log[(episode, tau)])
            later_segment += tau > t + length
            inside += tau <= t + length
    assert later_segment > 0 and inside > 0  # from later segments of the episode and from the window itself


def test_final_uses_the_episodes_last_achieved_goal():
    model, env = trained(150, manager_kwargs={**KW["manager_kwargs"], "her_kwargs": {"goal_selection_strategy": "final"}})
    ends = episode_ends(env)
    running = max(ends)  # the episode still running: its latest stored state
    stored_end = {}
    buffer = model.manager_buffer
    for row in range(buffer.size()):
        episode, t = code(buffer.observations[row, ACHIEVED])
        stored_end[episode] = max(stored_end.get(episode, 0), t + int(buffer.segment_lengths[row]))
    arrays, out, _, _, n_her = relabeled(model, 40, seed=0)
    assert n_her == 32
    for i in range(n_her):
        episode, _ = code(arrays.observations[i, ACHIEVED])
        goal_episode, tau = code(out.observations[i, DESIRED])
        assert goal_episode == episode and tau == (stored_end[episode] if episode == running else HORIZON)
    # no random draw for "final"
    state = np.random.get_state()
    relabel_env_goals(
        arrays, buffer, np.zeros(40, dtype=np.int64), np.zeros(40, dtype=np.int64), model.her_options,
        model._goal_env_layout, 0.1,
    )  # fmt: skip
    assert np.all(np.random.get_state()[1] == state[1])


def test_episode_goals_come_from_anywhere_in_the_same_episode():
    model, env = trained(150, manager_kwargs={**KW["manager_kwargs"], "her_kwargs": {"goal_selection_strategy": "episode"}})
    ends, earlier = episode_ends(env), 0
    for seed in range(3):
        arrays, out, _, _, n_her = relabeled(model, 40, seed)
        for i in range(n_her):
            episode, t = code(arrays.observations[i, ACHIEVED])
            goal_episode, tau = code(out.observations[i, DESIRED])
            assert goal_episode == episode and 0 < tau <= ends[episode]
            earlier += tau <= t
    assert earlier > 0


def test_episodes_the_ring_began_to_overwrite():
    """'future' and 'final' read only later (newer) rows; 'episode' skips an episode whose first rows are gone."""
    model, env = trained(100, manager_kwargs={"batch_size": 8, "buffer_size": 7})
    buffer = model.manager_buffer
    assert buffer.full
    rows = np.arange(buffer.size())
    intact = buffer.episode_start_intact(rows)
    assert intact.any() and not intact.all()  # the oldest stored episode lost its first segment(s)
    ends = episode_ends(env)
    last = buffer.episode_last_step(rows)
    for row in rows:
        episode, t = code(buffer.observations[row, ACHIEVED])
        state = buffer.episode_states(np.array([row]), last[row : row + 1])[0]
        assert code(state[ACHIEVED]) == (episode, min(ends[episode], last[row])) and t < last[row]
    layout = model._goal_env_layout
    arrays = buffer.get_arrays(rows)
    options = HerOptions(n_sampled_goal=1000, goal_selection_strategy="episode")  # relabel (nearly) every row
    out, n_her = relabel_env_goals(arrays, buffer, rows, np.zeros_like(rows), options, layout, 0.1)
    assert n_her == intact[: int(options.her_ratio * len(rows))].sum()
    kept = ~intact
    np.testing.assert_array_equal(out.observations[kept], arrays.observations[kept])


def test_info_dicts_reach_compute_reward_with_copy_info_dict():
    manager_kwargs = {**KW["manager_kwargs"], "her_kwargs": {"copy_info_dict": True}}
    model, env = trained(80, manager_kwargs=manager_kwargs)
    assert model.manager_buffer.segment_infos is not None
    env.seen_infos.clear()
    arrays, out, _, _, n_her = relabeled(model, 10, seed=0)
    infos = env.seen_infos[-1]  # the one vectorised call: the window steps of each relabeled row, row after row
    expected = []
    for i in range(n_her):
        episode, t = code(arrays.observations[i, ACHIEVED])
        expected += [(episode, t + s) for s in range(1, int(arrays.segment_mask[i].sum()) + 1)]
    assert [info["code"] for info in infos] == expected
    assert all("terminal_observation" not in info for info in infos)
    # off (SB3's default): empty dicts, and no infos are kept
    model, env = trained(80)
    assert model.manager_buffer.segment_infos is None
    env.seen_infos.clear()
    relabeled(model, 10, seed=0)
    assert all(info == {} for info in env.seen_infos[-1])


# ---------------------------------------------------------------------------------------------- HAC's hindsight actions
def test_hac_relabeling_trains_on_the_clipped_achieved_change(monkeypatch):
    model, _ = trained(
        60, manager_kwargs={**KW["manager_kwargs"], "relabel": "hac"}, goal_range=[0.5, 0.05], learning_starts=60
    )
    assert model.manager_config.relabel == "hac"
    seen = []
    real_update = hierarchy_module.sac_update

    def spy(policy, ent_coef, batch, *args, **kwargs):
        if policy is model.policy.manager:
            seen.append(batch)
        return real_update(policy, ent_coef, batch, *args, **kwargs)

    monkeypatch.setattr(hierarchy_module, "sac_update", spy)
    np.random.seed(5)
    th.manual_seed(5)
    model._manager_gradient_step()
    np.random.seed(5)
    th.manual_seed(5)
    data, _ = model._sample_manager_rows(model.manager_buffer, model.manager_config.batch_size)
    change = (data.next_observations - data.observations)[:, ACHIEVED].numpy()
    half = np.array([0.5, 0.05], dtype=np.float32)
    expected = np.clip(change, -half, half)
    assert np.any(np.abs(change[:, 1]) > 0.05)  # the clip matters for some rows
    np.testing.assert_allclose(seen[0].actions.numpy(), expected / half, rtol=1e-6)  # the SAC acts in [-1, 1]
    np.testing.assert_allclose(hindsight_action_goals(data, model.goal_box).numpy(), expected, rtol=1e-6)


def test_relabel_true_is_hiro_and_false_keeps_the_goal():
    for value, mode in [(True, "hiro"), ("HIRO", "hiro"), ("hac", "hac"), (False, False), (np.bool_(True), "hiro")]:
        model = HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), **{**KW, "manager_kwargs": {"relabel": value}})
        assert model.manager_config.relabel == mode


# ---------------------------------------------------------------------------------------------- save, load, old buffers
def test_a_saved_and_loaded_model_samples_the_same_relabeled_batch(tmp_path):
    model, env = trained(120, manager_kwargs={**KW["manager_kwargs"], "sliding_windows": True})
    model.save(tmp_path / "model")
    model.save_replay_buffer(tmp_path / "buffers")
    loaded = HierarchicalSAC.load(tmp_path / "model", env=StepCodedGoalEnv())
    loaded.load_replay_buffer(tmp_path / "buffers")
    assert loaded.is_goal_env and loaded.her_options == model.her_options
    assert loaded.worker_config.hindsight_fraction == 0.5
    batches = []
    for m in (model, loaded):
        np.random.seed(11)
        batches.append(m._sample_manager_rows(m.manager_buffer, 30))
    (a, n_a), (b, n_b) = batches
    assert n_a == n_b == 24
    for name, x, y in zip(a._fields, a, b):
        assert th.equal(x, y), name
    assert not th.equal(a.observations[:, DESIRED], th.as_tensor(REAL_GOAL, dtype=th.float32).expand(30, 2))
    loaded.learn(30, reset_num_timesteps=False)  # and it trains on, computing rewards in its new env


def test_a_buffer_pickled_before_the_episode_bookkeeping_still_loads(tmp_path):
    model, _ = trained(60)
    old = model.manager_buffer
    n_old = old.size()
    new_arrays = ("episode_steps", "episode_first_rows", "episode_first_serials", "episode_last_steps", "episode_envs")
    for name in (*new_arrays, "segment_infos"):
        del old.__dict__[name]
    for name in ("_episode_step", "_episode_first_row", "_episode_first_serial", "_episode_rows", "_pending_infos"):
        del old.__dict__[name]
    save_to_pkl(tmp_path / "old.pkl", {"worker": model.replay_buffer, "manager": old})
    other = HierarchicalSAC("MultiInputPolicy", StepCodedGoalEnv(), **KW)
    other.load_replay_buffer(tmp_path / "old.pkl")
    buffer = other.manager_buffer
    assert not buffer.episode_known(np.arange(n_old)).any()  # old rows: episode unknown, never relabeled
    data, n_her = other._sample_manager_rows(buffer, 20)
    assert n_her == 0 and data is not None
    other.learn(40, reset_num_timesteps=False)
    assert buffer.episode_known(np.arange(n_old, buffer.size())).all()
    _, n_her = other._sample_manager_rows(buffer, 20)
    assert n_her > 0
    # the env is not pickled with the buffer
    assert pickle.loads(pickle.dumps(buffer)).env is None and buffer.env is other.env


def test_growing_the_ring_keeps_the_episode_bookkeeping():
    model, _ = trained(100, manager_kwargs={"batch_size": 8, "buffer_size": 7})
    buffer = model.manager_buffer
    rows = np.arange(buffer.size())
    before = {code(buffer.observations[r, ACHIEVED]): buffer.episode_states(np.array([r]), buffer.episode_last_step([r]))
              for r in rows}  # fmt: skip
    intact = {code(buffer.observations[r, ACHIEVED]): bool(buffer.episode_start_intact(np.array([r]))[0]) for r in rows}
    buffer.grow(50)
    for r in range(buffer.size()):
        key = code(buffer.observations[r, ACHIEVED])
        np.testing.assert_array_equal(buffer.episode_states(np.array([r]), buffer.episode_last_step([r])), before[key])
        assert bool(buffer.episode_start_intact(np.array([r]))[0]) == intact[key]
    model.learn(30, reset_num_timesteps=False)  # the open episode goes on at its rows' new places
    last = buffer.size() - 1
    episode, t = code(buffer.observations[last, ACHIEVED])
    assert buffer.episode_last_step([last])[0] >= t + buffer.segment_lengths[last]


# ---------------------------------------------------------------------------------------------- Box envs: unchanged
def test_box_envs_get_the_plain_batches_and_no_extra_random_draws(tiny_kwargs):
    default = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", **tiny_kwargs).learn(150)
    manager_off = {**tiny_kwargs["manager_kwargs"], "her_kwargs": None, "relabel": "hiro"}
    off = HierarchicalSAC(
        "MlpPolicy", "sb3_hier/PointMass-v0", **{**tiny_kwargs, "manager_kwargs": manager_off},
        worker_kwargs={"hindsight_fraction": 0.0},
    ).learn(150)  # fmt: skip
    assert default.her_options is None and default.worker_config.hindsight_fraction == 0.0
    for (name, a), b in zip(default.policy.state_dict().items(), off.policy.state_dict().values()):
        assert th.equal(a, b), name
    np.random.seed(2)
    data, n_her = default._sample_manager_rows(default.manager_buffer, 16)
    after = np.random.get_state()[1].copy()
    np.random.seed(2)
    plain = default.manager_buffer.get(default.manager_buffer.sample_rows(16))
    assert n_her == 0 and np.array_equal(np.random.get_state()[1], after)
    for name, x, y in zip(plain._fields, data, plain):
        assert th.equal(x, y), name


# ---------------------------------------------------------------------------------------------- gymnasium-robotics
def test_point_maze_relabeled_rewards_are_the_mazes_sparse_reward():
    pytest.importorskip("gymnasium_robotics")
    env = gym.make("sb3_hier/PointMaze_UMaze-v3")
    try:
        model = HierarchicalSAC(
            "MultiInputPolicy", env, policy_kwargs=dict(net_arch=[8]), learning_starts=60, batch_size=8,
            buffer_size=1_000, manager_kwargs={"batch_size": 40, "buffer_size": 200}, manager_period=5, seed=0,
        )  # fmt: skip
        assert model.is_goal_env and model.her_options is not None and model.worker_config.hindsight_fraction == 0.5
        layout = GoalEnvLayout.from_flat(FlatObservation(env.observation_space))
        np.testing.assert_array_equal(model.goal_dims, layout.achieved)  # goal_dims="auto": achieved_goal
        assert model.goal_box.pending  # goal_range="auto": measured in the warm-up
        model.learn(300)
        assert not model.goal_box.pending and model.logger.name_to_value["train/manager_her_rate"] == pytest.approx(0.8)
        arrays, out, _, _, n_her = relabeled(model, 40, seed=0)
        maze = env.unwrapped
        for i in range(n_her):
            goal = out.observations[i, layout.desired]
            length = int(arrays.segment_mask[i].sum())
            after = [*arrays.segment_observations[i, 1:length], arrays.next_observations[i]]
            paid = sum(float(maze.compute_reward(s[layout.achieved], goal, {})) for s in after)
            assert out.rewards[i] == pytest.approx(0.1 * paid)
    finally:
        env.close()


def test_her_replay_buffer_by_name_in_a_config():
    hp, _ = cfg.resolve("sac", {"replay_buffer_class": "HerReplayBuffer", "replay_buffer_kwargs": "dict(n_sampled_goal=4)"})
    assert hp["replay_buffer_class"] is HerReplayBuffer and hp["replay_buffer_kwargs"] == {"n_sampled_goal": 4}
    with pytest.raises(cfg.ConfigError, match=r"replay_buffer_class='Her': .*valid: DictReplayBuffer, HerReplayBuffer"):
        cfg.resolve("sac", {"replay_buffer_class": "Her"})


def test_a_flat_sac_her_run_is_evaluated_from_its_folder(tmp_path, capsys):
    """SB3 loads a HerReplayBuffer model only with an env: ``sb3-hier evaluate`` passes the run's."""
    pytest.importorskip("gymnasium_robotics")
    from sb3_hier.__main__ import main
    from sb3_hier.experiments.evaluate import load_model
    from sb3_hier.experiments.train import train

    run = tmp_path / "sac_her"
    small = {"learning_starts": 310, "batch_size": 8, "policy_kwargs": "dict(net_arch=[8])"}
    train("sac", "sb3_hier/PointMaze_UMaze-v3", run, timesteps=320, config=ROOT / "zoo_configs/her/sac.yml", hparams=small)
    model, _ = load_model(run)
    assert isinstance(model.replay_buffer, HerReplayBuffer)
    out = tmp_path / "final.csv"
    assert main(["evaluate", str(run), "--episodes", "1", "--out", str(out)]) == 0
    assert out.read_text().splitlines()[1].startswith("0.0,0.0,,True,")
    bare = tmp_path / "bare.zip"
    bare.write_bytes((run / "model.zip").read_bytes())
    with pytest.raises(cfg.ConfigError, match="trained with HerReplayBuffer.*env=..."):
        load_model(bare, algo="sac")


def test_a_stored_segment_knows_its_episode():
    """Hand-driven buffer: two envs, the second with a reset outside an episode end."""
    buf = ManagerSegmentBuffer(10, obs_dim=1, goal_dim=1, action_dim=1, segment_length=2, n_envs=2)
    zero = np.zeros((2, 1), dtype=np.float32)

    def step(t):
        obs = np.array([[t], [100 + t]], dtype=np.float32)
        return buf.record_step(obs, zero, np.zeros(2))

    buf.start_segment(np.array([0, 1]), zero, zero)
    step(0), step(1)
    buf.end_segment(0, np.array([2.0]), terminated=False, truncated=False)
    buf.end_segment(1, np.array([102.0]), terminated=False, truncated=False)
    buf.start_segment(np.array([0, 1]), zero, zero)
    step(2)
    buf.end_segment(0, np.array([3.0]), terminated=True, truncated=False)  # env 0's episode ends after 3 steps
    buf.start_segment(np.array([0]), zero[:1], zero[:1])
    step(3)
    buf.end_segment(1, np.array([104.0]), terminated=False, truncated=False)
    # rows: 0 = env 0 steps 0-1, 1 = env 1 steps 0-1, 2 = env 0 step 2 (end), 3 = env 1 steps 2-3
    assert buf.episode_steps[:4].tolist() == [0, 0, 2, 2]
    assert buf.episode_first_rows[:4].tolist() == [0, 1, 0, 1]
    assert buf.episode_last_steps[:4].tolist() == [3, -1, 3, -1]  # written when the episode ends; env 1's runs
    assert buf.episode_last_step(np.arange(4)).tolist() == [3, 4, 3, 4]
    assert buf.episode_states(np.array([0, 0, 1, 1]), np.array([1, 3, 2, 4]))[:, 0].tolist() == [1.0, 3.0, 102.0, 104.0]
    with pytest.raises(ValueError, match="steps: every step"):
        buf.episode_states(np.array([2]), np.array([2]))  # not after row 2's start
    buf.reset_pending()  # env 1's episode is cut: its next segment starts a new one
    buf.start_segment(np.array([0, 1]), zero, zero)
    step(9)
    buf.end_segment(1, np.array([110.0]), terminated=False, truncated=False)
    assert (buf.episode_steps[4], buf.episode_first_rows[4], buf.episode_last_step([4])[0]) == (0, 4, 1)
    assert buf.episode_last_steps[[1, 3]].tolist() == [4, 4]  # the reset ended env 1's episode
