"""Worker hindsight (``worker_kwargs["hindsight_fraction"]``): HER's "future" goals restricted to the manager segment
(HAC).

The pure functions are checked on hand-made segments with known numbers; the algorithm tests check the batch the
worker's update receives, the option's errors, n-step discounts, save/load, and that 0.0 leaves the plain algorithm's
batch (and random draws) untouched.
"""

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import NStepReplayBuffer

from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.hindsight import hindsight_transitions, sample_hindsight_indices

PAD = 1e6  # what padding steps and unused rows hold in the hand-made buffer: it must never reach an output


class PlaneEnv(gym.Env):
    """obs = [x, t, y]; (x, y) moves by the action; the episode terminates after ``length`` steps."""

    def __init__(self, length: int = 12) -> None:
        self.observation_space = spaces.Box(-100, 100, shape=(3,), dtype=np.float32)
        self.action_space = spaces.Box(-1, 1, shape=(2,), dtype=np.float32)
        self.length = length
        self.goal_spec = {"dims": (0, 2), "ranges": (1.0, 1.0)}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._pos, self._t = np.zeros(2), 0
        return self._obs(), {}

    def _obs(self):
        return np.array([self._pos[0], self._t, self._pos[1]], dtype=np.float32)

    def step(self, action):
        self._pos = self._pos + np.asarray(action, dtype=np.float64)
        self._t += 1
        return self._obs(), 0.0, self._t >= self.length, False, {}


@pytest.fixture
def kwargs(tiny_kwargs):
    return {**tiny_kwargs, "policy_kwargs": dict(net_arch=[16])}


def hand_made_buffer():
    """Three rows, c = 4, obs = [x, t, y], goal dims (x, y).

    row 0: k = 4, (x, y) = (0, 0) (1, 0) (3, 4) (6, 8), then s_4 = (10, 8); the episode terminated there.
    row 1: k = 2 (< c), (x, y) = (5, 0) (4, 0), then s_2 = (2, 0); the episode was truncated there.
    row 2: never stored (n_stored = 2). Padding steps and row 2 hold PAD.
    """
    c, obs_dim = 4, 3
    seg_obs = np.full((3, c, obs_dim), PAD, dtype=np.float32)
    seg_act = np.full((3, c, 2), PAD, dtype=np.float32)
    nxt = np.full((3, obs_dim), PAD, dtype=np.float32)
    seg_obs[0] = [[0, 0, 0], [1, 1, 0], [3, 2, 4], [6, 3, 8]]
    nxt[0] = [10, 4, 8]
    seg_obs[1, :2] = [[5, 0, 0], [4, 1, 0]]
    nxt[1] = [2, 2, 0]
    seg_act[0] = [[0.0, -0.0], [0.1, -0.1], [0.2, -0.2], [0.3, -0.3]]
    seg_act[1, :2] = [[0.5, -0.5], [0.6, -0.6]]
    return dict(
        segment_observations=seg_obs,
        segment_actions=seg_act,
        next_observations=nxt,
        segment_lengths=np.array([4, 2, 0]),
        dones=np.array([1.0, 1.0, 0.0], dtype=np.float32),
        timeouts=np.array([0.0, 1.0, 0.0], dtype=np.float32),
    )


DIMS = np.array([0, 2])


def test_hindsight_transitions_on_a_hand_made_segment():
    # (row, i, j): inside row 0, row 0 ending at s_k, row 1 (k = 2 < c) ending at s_k, row 1 from its first step
    rows, steps, achieved = np.array([0, 0, 1, 1]), np.array([1, 3, 1, 0]), np.array([3, 4, 2, 2])
    out = hindsight_transitions(**hand_made_buffer(), rows=rows, steps=steps, achieved=achieved, dims=DIMS, reward_scale=2.0)
    np.testing.assert_array_equal(out.observations, [[1, 1, 0], [6, 3, 8], [4, 1, 0], [5, 0, 0]])
    np.testing.assert_array_equal(out.next_observations, [[3, 2, 4], [10, 4, 8], [2, 2, 0], [4, 1, 0]])
    # g_i = s_j − s_i on the goal dims
    np.testing.assert_array_equal(out.goals, [[5, 8], [4, 0], [-2, 0], [-3, 0]])
    # g_{i+1} = s_i + g_i − s_{i+1} = s_j − s_{i+1}
    np.testing.assert_array_equal(out.next_goals, [[3, 4], [0, 0], [0, 0], [-2, 0]])
    # r = scale × −‖s_j − s_{i+1}‖: a 3-4-5 triangle, two goals reached at the next step, one 2 short
    np.testing.assert_allclose(out.rewards, [-10.0, 0.0, 0.0, -4.0])
    np.testing.assert_array_equal(out.actions, np.float32([[0.1, -0.1], [0.3, -0.3], [0.6, -0.6], [0.5, -0.5]]))
    np.testing.assert_array_equal(out.dones, [0, 0, 0, 0])  # the worker bootstraps through everything by default
    assert all(a.dtype == np.float32 for a in out)


def test_hindsight_dones_cut_only_the_last_step_of_a_terminated_segment():
    # row 0 terminated at its last step (i = 3); i = 2 of row 0 is not its last; row 1 ended by truncation
    rows, steps, achieved = np.array([0, 0, 1]), np.array([3, 2, 1]), np.array([4, 4, 2])
    buffer = hand_made_buffer()
    cut = hindsight_transitions(**buffer, rows=rows, steps=steps, achieved=achieved, dims=DIMS, cut_at_termination=True)
    np.testing.assert_array_equal(cut.dones, [1, 0, 0])
    kept = hindsight_transitions(**buffer, rows=rows, steps=steps, achieved=achieved, dims=DIMS)
    np.testing.assert_array_equal(kept.dones, [0, 0, 0])


@pytest.mark.parametrize(
    "rows, steps, achieved, word",
    [
        ([0], [1], [1], "achieved"),  # j = i: not a later step
        ([0], [2], [1], "achieved"),  # j < i
        ([1], [0], [3], "achieved"),  # j past s_k of a short segment
        ([1], [2], [2], "steps"),  # i = k of a short segment: a padding step
        ([0], [-1], [1], "steps"),
    ],
)
def test_hindsight_transitions_refuse_indices_outside_the_segment(rows, steps, achieved, word):
    with pytest.raises(ValueError, match=word):
        hindsight_transitions(**hand_made_buffer(), rows=rows, steps=steps, achieved=achieved, dims=DIMS)


def test_sampled_indices_are_future_steps_of_stored_segments_only():
    buffer = hand_made_buffer()
    lengths = buffer["segment_lengths"].copy()
    lengths[2] = 99  # an unused row with a bogus length: it must never be drawn
    rows, steps, achieved = sample_hindsight_indices(lengths, n_stored=2, n_samples=20_000, rng=np.random.default_rng(0))
    triples = set(zip(rows.tolist(), steps.tolist(), achieved.tolist()))
    # every (i, j) with 0 <= i < j <= k, and nothing else: j = i, j > k and i >= k never occur
    expected = {(r, i, j) for r, k in ((0, 4), (1, 2)) for i in range(k) for j in range(i + 1, k + 1)}
    assert triples == expected
    # rows uniformly, i uniformly in [0, k), j uniformly in (i, k]
    assert np.mean(rows == 0) == pytest.approx(0.5, abs=0.02)
    first = rows == 0
    np.testing.assert_allclose(np.bincount(steps[first], minlength=4) / first.sum(), 0.25, atol=0.02)
    from_0 = first & (steps == 0)
    np.testing.assert_allclose(np.bincount(achieved[from_0], minlength=5)[1:] / from_0.sum(), 0.25, atol=0.03)
    # end to end: no padding value ever reaches a transition
    buffer["segment_lengths"] = lengths
    out = hindsight_transitions(**buffer, rows=rows, steps=steps, achieved=achieved, dims=DIMS)
    assert all(np.all(np.abs(a) < PAD / 2) for a in out)


def test_sampling_without_a_generator_follows_numpys_seeded_global_state():
    lengths = np.array([4, 2])
    np.random.seed(5)
    a = sample_hindsight_indices(lengths, 2, 50)
    np.random.seed(5)
    b = sample_hindsight_indices(lengths, 2, 50)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    with pytest.raises(ValueError, match="n_stored"):
        sample_hindsight_indices(lengths, 0, 5)


# ---------------------------------------------------------------------- in the algorithms
def recorded_batches(model):
    """Wrap the model's worker gradient step to keep every batch it receives."""
    batches = []
    step = model._worker_gradient_step

    def keep(batch, i):
        batches.append(batch)
        return step(batch, i)

    model._worker_gradient_step = keep
    return batches


def is_hindsight_row(model, worker_obs, worker_next_obs):
    """Is (s_i ⊕ g_i, s_{i+1} ⊕ g_{i+1}) a consecutive pair of a stored segment, with s_i + g_i a later state of it?"""
    buffer, dims, obs_dim = model.manager_buffer, model.goal_box.dims, model._flat_obs.dim
    s, g, s_next = worker_obs[:obs_dim], worker_obs[obs_dim:], worker_next_obs[:obs_dim]
    for row in range(buffer.size()):
        k = buffer.segment_lengths[row]
        states = np.concatenate([buffer.segment_observations[row, :k], buffer.next_observations[row][None]])
        for i in range(k):
            if np.allclose(states[i], s) and np.allclose(states[i + 1], s_next):
                if any(np.allclose(states[j, dims], s[dims] + g, atol=1e-5) for j in range(i + 1, k + 1)):
                    return True
    return False


@pytest.mark.parametrize("algo", [HierarchicalSAC, HierarchicalDDPG])
def test_learn_with_half_the_worker_batch_in_hindsight(algo, kwargs):
    model = algo("MlpPolicy", PlaneEnv(), worker_kwargs={"hindsight_fraction": 0.5}, **kwargs)
    batches = recorded_batches(model)
    model.learn(300)
    assert len(batches) == 300 - kwargs["learning_starts"]
    assert all(len(b.observations) == len(b.rewards) == kwargs["batch_size"] for b in batches)
    assert model._n_hindsight_rows(kwargs["batch_size"]) == 8
    last = batches[-1]
    obs, next_obs = last.observations.numpy(), last.next_observations.numpy()
    # the second half holds hindsight rows, the first half the worker buffer's (whose s + g is a manager target)
    assert all(is_hindsight_row(model, obs[r], next_obs[r]) for r in range(8, 16))
    assert not any(is_hindsight_row(model, obs[r], next_obs[r]) for r in range(8))
    # every row, real or hindsight, is paid −‖g_{i+1}‖ (intrinsic_reward_scale = 1, no env reward)
    np.testing.assert_allclose(last.rewards[:, 0].numpy(), -np.linalg.norm(next_obs[:, 3:], axis=1), rtol=1e-5, atol=1e-5)
    assert np.all(last.dones.numpy() == 0)
    assert all(bool(th.isfinite(p).all()) for p in model.policy.parameters())


def test_fraction_zero_is_the_plain_batch_with_the_same_random_draws(kwargs, monkeypatch):
    model = HierarchicalSAC("MlpPolicy", PlaneEnv(), **kwargs).learn(100)
    assert model.worker_config.hindsight_fraction == 0.0 and model._n_hindsight_rows(16) == 0
    np.random.seed(1)
    plain = model.replay_buffer.sample(16)
    after_plain = np.random.randint(2**31)
    np.random.seed(1)
    monkeypatch.setattr("sb3_hier.common.hindsight.sample_hindsight_indices", None)  # never reached
    batch = model._sample_worker_batch(16)
    assert np.random.randint(2**31) == after_plain
    for x, y in zip(plain[:5], batch[:5]):
        assert th.equal(x, y)


def test_hindsight_rows_before_the_first_segment_is_stored(kwargs):
    model = HierarchicalSAC("MlpPolicy", PlaneEnv(), worker_kwargs={"hindsight_fraction": 0.5}, **kwargs)
    assert model._n_hindsight_rows(16) == 0  # empty manager buffer: the whole batch is regular
    model.learn(60)
    assert model._n_hindsight_rows(16) == 8 and model._n_hindsight_rows(1) == 0  # never the whole batch
    model.worker_config.hindsight_fraction = 0.99
    assert model._n_hindsight_rows(16) == 15


def test_n_step_buffer_hindsight_rows_are_discounted_one_step(kwargs):
    model = HierarchicalSAC(
        "MlpPolicy",
        PlaneEnv(),
        worker_kwargs={"hindsight_fraction": 0.25},
        replay_buffer_class=NStepReplayBuffer,
        replay_buffer_kwargs={"n_steps": 3, "gamma": 0.99},
        **kwargs,
    ).learn(120)
    batch = model._sample_worker_batch(16)
    assert batch.discounts.shape == (16, 1)
    np.testing.assert_allclose(batch.discounts[12:].numpy(), 0.99)


@pytest.mark.parametrize(
    "value, error",
    [
        ("0.5", TypeError),
        (True, TypeError),
        (None, TypeError),
        (1.0, ValueError),
        (-0.1, ValueError),
        (float("nan"), ValueError),
    ],
)
def test_hindsight_fraction_is_checked_at_construction(value, error):
    with pytest.raises(error, match=r"worker_kwargs\['hindsight_fraction'\]=.*\[0, 1\)"):
        HierarchicalSAC("MlpPolicy", PlaneEnv(), worker_kwargs={"hindsight_fraction": value})
    with pytest.raises(error, match=r"worker_kwargs\['hindsight_fraction'\]"):
        HierarchicalDDPG("MlpPolicy", PlaneEnv(), worker_kwargs={"hindsight_fraction": value})
    model = HierarchicalSAC("MlpPolicy", PlaneEnv(), worker_kwargs={"hindsight_fraction": np.int64(0)})
    accepted = model.worker_config.hindsight_fraction
    assert type(accepted) is float and accepted == 0.0


def test_hindsight_fraction_survives_save_and_load(kwargs, tmp_path):
    model = HierarchicalSAC("MlpPolicy", PlaneEnv(), worker_kwargs={"hindsight_fraction": 0.25}, **kwargs).learn(80)
    model.save(tmp_path / "m")
    loaded = HierarchicalSAC.load(tmp_path / "m", env=PlaneEnv())
    assert loaded.worker_kwargs == {"hindsight_fraction": 0.25} and loaded.worker_config.hindsight_fraction == 0.25
    batches = recorded_batches(loaded)
    loaded.learn(80)  # a fresh manager buffer fills, then a quarter of each batch is hindsight
    assert loaded._n_hindsight_rows(16) == 4 and len(batches) > 0
