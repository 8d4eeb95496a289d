"""The manager's segment buffer: per-env segments of different lengths, masks, ring overwrite."""

import numpy as np
import pytest

from sb3_hier.common.buffers import ManagerSegmentBuffer


def _buffer(size=10, n_envs=2, c=3):
    return ManagerSegmentBuffer(size, obs_dim=2, goal_dim=1, action_dim=1, segment_length=c, n_envs=n_envs)


def test_segments_of_two_envs_end_at_different_times():
    buf = _buffer()
    buf.start_segment(np.array([0, 1]), np.array([[0.0, 0.0], [10.0, 10.0]]), np.array([[1.0], [2.0]]))
    for t in range(2):
        buf.record_step(np.array([[t, 0.0], [10.0 + t, 10.0]]), np.array([[0.1 * t], [0.2 * t]]), np.array([1.0, 2.0]))
    # env 1's episode ends after 2 steps (truncated); env 0 goes on for a full segment of c = 3
    buf.end_segment(1, np.array([12.0, 10.0]), terminated=False, truncated=True)
    buf.start_segment(np.array([1]), np.array([[20.0, 20.0]]), np.array([[-1.0]]))
    buf.record_step(np.array([[2.0, 0.0], [20.0, 20.0]]), np.array([[0.2], [0.5]]), np.array([1.0, 5.0]))
    buf.end_segment(0, np.array([3.0, 0.0]), terminated=True, truncated=False)
    assert buf.size() == 2
    s = buf.get(np.array([0, 1]))
    # row 0 = env 1's short segment, row 1 = env 0's full one
    np.testing.assert_allclose(s.segment_mask.numpy(), [[1, 1, 0], [1, 1, 1]])
    np.testing.assert_allclose(s.rewards.numpy().ravel(), [4.0, 3.0])
    np.testing.assert_allclose(s.goals.numpy().ravel(), [2.0, 1.0])
    np.testing.assert_allclose(s.observations.numpy(), [[10, 10], [0, 0]])
    np.testing.assert_allclose(s.next_observations.numpy(), [[12, 10], [3, 0]])
    # a truncation is not a terminal state (the manager still bootstraps), a termination is
    np.testing.assert_allclose(s.dones.numpy().ravel(), [0.0, 1.0])
    np.testing.assert_allclose(s.segment_observations.numpy()[1, :, 0], [0, 1, 2])
    np.testing.assert_allclose(s.segment_actions.numpy()[0, :, 0], [0.0, 0.2, 0.0])
    assert buf.pending_lengths().tolist() == [0, 1]


def test_ring_buffer_overwrites_the_oldest():
    buf = _buffer(size=2, n_envs=1, c=1)
    for k in range(3):
        buf.start_segment(np.array([0]), np.array([[k, k]]), np.array([[k]]))
        buf.record_step(np.array([[k, k]]), np.array([[0.0]]), np.array([float(k)]))
        buf.end_segment(0, np.array([k, k]), False, False)
    assert buf.size() == 2 and buf.full
    assert sorted(buf.goals[:, 0].tolist()) == [1.0, 2.0]


def test_misuse_is_reported():
    buf = _buffer(n_envs=1, c=1)
    with pytest.raises(RuntimeError, match="start_segment"):
        buf.record_step(np.zeros((1, 2)), np.zeros((1, 1)), np.zeros(1))
    with pytest.raises(RuntimeError, match="empty"):
        buf.sample(4)
    with pytest.raises(ValueError, match="manager_buffer_size"):
        _buffer(size=0)


def test_growing_an_sb3_replay_buffer_keeps_its_transitions_oldest_first():
    from gymnasium import spaces
    from stable_baselines3.common.buffers import ReplayBuffer

    from sb3_hier.common.buffers import grow_replay_buffer

    box = spaces.Box(-10, 10, (2,))
    buf = ReplayBuffer(4, box, spaces.Box(-1, 1, (1,)), n_envs=1)
    for k in range(6):  # wraps: transitions 2..5 remain
        buf.add(np.full((1, 2), k), np.full((1, 2), k + 0.5), np.full((1, 1), 0.1 * k), np.array([k]), np.array([False]),
                [{}])  # fmt: skip
    assert grow_replay_buffer(buf, 10)
    assert (buf.buffer_size, buf.pos, buf.full, buf.size()) == (10, 4, False, 4)
    np.testing.assert_array_equal(buf.observations[:4, 0, 0], [2, 3, 4, 5])
    np.testing.assert_array_equal(buf.next_observations[:4, 0, 0], [2.5, 3.5, 4.5, 5.5])
    np.testing.assert_allclose(buf.actions[:4, 0, 0], [0.2, 0.3, 0.4, 0.5])
    np.testing.assert_array_equal(buf.rewards[:4, 0], [2, 3, 4, 5])
    buf.add(np.full((1, 2), 6), np.full((1, 2), 6.5), np.zeros((1, 1)), np.array([6]), np.array([False]), [{}])
    assert buf.observations[4, 0, 0] == 6 and buf.size() == 5
    # next observations kept in the following row cannot be reordered: the buffer is left as it is
    act = spaces.Box(-1, 1, (1,))
    packed = ReplayBuffer(4, box, act, n_envs=1, optimize_memory_usage=True, handle_timeout_termination=False)
    assert not grow_replay_buffer(packed, 10) and packed.buffer_size == 4


def test_growing_an_sb3_dict_replay_buffer_grows_every_observation_key():
    from gymnasium import spaces
    from stable_baselines3.common.buffers import DictReplayBuffer

    from sb3_hier.common.buffers import grow_replay_buffer

    obs_space = spaces.Dict({"a": spaces.Box(-10, 10, (2,)), "b": spaces.Box(-10, 10, (1,))})
    buf = DictReplayBuffer(3, obs_space, spaces.Box(-1, 1, (1,)), n_envs=1)

    def obs(k):
        return {"a": np.full((1, 2), k), "b": np.full((1, 1), -k)}

    for k in range(5):  # wraps: transitions 2..4 remain
        buf.add(obs(k), obs(k + 0.5), np.zeros((1, 1)), np.array([k]), np.array([False]), [{}])
    assert grow_replay_buffer(buf, 8)
    assert (buf.buffer_size, buf.pos, buf.full) == (8, 3, False)
    for key, sign in (("a", 1), ("b", -1)):
        assert buf.observations[key].shape[0] == buf.next_observations[key].shape[0] == 8
        np.testing.assert_array_equal(buf.observations[key][:3, 0, 0], sign * np.array([2, 3, 4]))
        np.testing.assert_array_equal(buf.next_observations[key][:3, 0, 0], sign * np.array([2.5, 3.5, 4.5]))
    np.testing.assert_array_equal(buf.rewards[:3, 0], [2, 3, 4])
