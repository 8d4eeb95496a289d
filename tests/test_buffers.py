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
    with pytest.raises(ValueError, match=r"manager_kwargs\['buffer_size'\]=0"):
        _buffer(size=0)
