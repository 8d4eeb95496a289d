"""The paper's goal equations against hand-computed values, the goal configuration's errors, and the goal box."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from sb3_hier.common.goals import (
    GoalBox,
    GoalSpec,
    candidate_goals,
    goal_transition,
    intrinsic_reward,
    resolve_goal_config,
    rollout_goals,
)

OBS_SPACE = spaces.Box(-10, 10, shape=(6,), dtype=np.float32)


def test_goal_transition_hand_computed():
    s = np.array([1.0, 2.0, 9.0, 9.0])
    g = np.array([0.5, -1.0])
    s_next = np.array([1.25, 1.0, -3.0, 7.0])
    dims = np.array([0, 1])
    # g' = s + g − s' on dims 0, 1: (1 + 0.5 − 1.25, 2 − 1 − 1) = (0.25, 0)
    np.testing.assert_allclose(goal_transition(s, g, s_next, dims), [0.25, 0.0])
    # the absolute target s + g is invariant
    np.testing.assert_allclose(s[dims] + g, s_next[dims] + goal_transition(s, g, s_next, dims))


def test_goal_transition_uses_the_given_dims_only():
    s = np.array([[0.0, 5.0, 1.0]])
    s_next = np.array([[0.0, -5.0, 2.0]])
    np.testing.assert_allclose(goal_transition(s, np.array([[1.0]]), s_next, np.array([2])), [[0.0]])


def test_intrinsic_reward_hand_computed():
    s = np.array([[0.0, 0.0, 7.0], [1.0, 1.0, 0.0]])
    g = np.array([[3.0, 4.0], [0.0, 0.0]])
    s_next = np.array([[0.0, 0.0, -7.0], [1.0, 2.0, 0.0]])
    dims = np.array([0, 1])
    # env 0: nothing moved, still 3-4-5 away → −5; env 1: moved 1 away from a zero goal → −1
    np.testing.assert_allclose(intrinsic_reward(s, g, s_next, dims), [-5.0, -1.0])
    # reaching the goal exactly pays 0
    assert intrinsic_reward(s[:1], g[:1], np.array([[3.0, 4.0, 0.0]]), dims)[0] == 0.0


def test_rollout_goals_equals_iterated_transition():
    rng = np.random.default_rng(0)
    states = rng.normal(size=(5, 3))  # s_0..s_4, goal dims = all 3
    g0 = rng.normal(size=3)
    expected = [g0]
    for i in range(4):
        expected.append(goal_transition(states[i], expected[-1], states[i + 1], np.arange(3)))
    got = rollout_goals(th.as_tensor(g0)[None, None, :], th.as_tensor(states)[None])[0, 0].numpy()
    np.testing.assert_allclose(got, np.stack(expected), atol=1e-12)


def test_candidate_goals_layout_and_clipping():
    stored = th.tensor([[0.1, -0.2]])
    achieved = th.tensor([[5.0, 0.3]])  # outside the range on dim 0
    rng = th.tensor([1.0, 1.0])
    cands = candidate_goals(stored, achieved, rng, n_samples=8, generator=th.Generator().manual_seed(0))
    assert cands.shape == (1, 10, 2)
    np.testing.assert_allclose(cands[0, 0], stored[0])
    np.testing.assert_allclose(cands[0, 1], [1.0, 0.3])  # the achieved change, clipped into the box
    assert cands.abs().max() <= 1.0
    # the 8 samples spread around the achieved change with std 0.5 × range (loose check on many samples)
    many = candidate_goals(th.zeros(1, 2), th.zeros(1, 2), th.tensor([10.0, 10.0]), n_samples=4000)
    std = many[0, 2:].std(dim=0)
    assert th.allclose(std, th.tensor([5.0, 5.0]), rtol=0.1)


def test_resolve_goal_config_explicit_and_broadcast():
    dims, ranges = resolve_goal_config(OBS_SPACE, [0, 2], 0.5)
    assert dims.tolist() == [0, 2] and ranges.tolist() == [0.5, 0.5]
    dims, ranges = resolve_goal_config(OBS_SPACE, np.array([1]), [2.0])
    assert dims.tolist() == [1] and ranges.tolist() == [2.0]


class _EnvWithSpec:
    goal_spec = GoalSpec(dims=(3, 4), ranges=(0.1, 0.2))

    @property
    def unwrapped(self):
        return self


def test_resolve_goal_config_auto_reads_the_env_spec():
    dims, ranges = resolve_goal_config(OBS_SPACE, "auto", "auto", env=_EnvWithSpec())
    assert dims.tolist() == [3, 4]
    np.testing.assert_allclose(ranges, [0.1, 0.2])


@pytest.mark.parametrize(
    "goal_dims, goal_range, error, words",
    [
        ([], 1.0, ValueError, "goal_dims"),
        ([6], 1.0, ValueError, "goal_dims"),
        ([-1], 1.0, ValueError, "goal_dims"),
        ([0, 0], 1.0, ValueError, "distinct"),
        ([0.5], 1.0, TypeError, "goal_dims"),
        ([0, 1], [1.0, 2.0, 3.0], ValueError, "goal_range"),
        ([0, 1], [1.0, 0.0], ValueError, "goal_range"),
        ([0, 1], -1.0, ValueError, "goal_range"),
        ([0, 1], [1.0, np.nan], ValueError, "finite"),
        ([0, 1], [np.inf, 1.0], ValueError, "finite"),
        ([0, 1], "wide", ValueError, "goal_range"),
        ("auto", 1.0, ValueError, "goal_spec"),
    ],
)
def test_resolve_goal_config_errors_name_the_argument(goal_dims, goal_range, error, words):
    with pytest.raises(error, match=words):
        resolve_goal_config(OBS_SPACE, goal_dims, goal_range, env=None)


def test_dict_observation_space_is_refused_with_a_flatten_hint():
    # resolve_goal_config works on the flat space; the algorithms pass FlatObservation(space).space for a Dict
    dict_space = spaces.Dict({"a": spaces.Box(-1, 1, shape=(2,))})
    with pytest.raises(TypeError, match="FlatObservation"):
        resolve_goal_config(dict_space, [0], 1.0)


def test_goal_box_holds_dims_and_half_range_as_arrays():
    box = GoalBox([3, 1], [0.5, 2])
    assert box.dims.dtype == np.int64 and box.half_range.dtype == np.float32
    assert box.dims.tolist() == [3, 1] and box.half_range.tolist() == [0.5, 2.0]
    assert box.dim == 2 and not box.pending
    assert box.space == spaces.Box(np.array([-0.5, -2.0]), np.array([0.5, 2.0]), dtype=np.float32)
    # 10 % of the half-range norm: 0.1 · √(0.25 + 4)
    assert box.default_tolerance() == pytest.approx(0.1 * np.sqrt(4.25))
    dims, half_range = box.tensors("cpu")
    assert dims.tolist() == [3, 1] and half_range.tolist() == [0.5, 2.0]
    assert box.tensors("cpu")[1] is half_range  # made once per device


def test_goal_box_set_half_range_ends_pending_and_refreshes_the_tensors():
    box = GoalBox([0, 2], np.ones(2), pending=True)
    assert box.pending and box.tensors("cpu")[1].tolist() == [1.0, 1.0]
    box.set_half_range(np.array([0.25, 4.0]))
    assert not box.pending and box.half_range.tolist() == [0.25, 4.0]
    assert box.tensors("cpu")[1].tolist() == [0.25, 4.0]  # not the tensor of the pending range
    assert box.space.high.tolist() == [0.25, 4.0]
    for bad in ([1.0], [1.0, 0.0], [1.0, -2.0], [1.0, np.nan]):
        with pytest.raises(ValueError, match="need 2 positive half-widths"):
            box.set_half_range(np.array(bad))
    assert box.half_range.tolist() == [0.25, 4.0]  # a refused range leaves the box as it was


def test_goal_box_pickles_its_configuration_only():
    import pickle

    box = GoalBox([1], [0.5], pending=True)
    box.tensors("cpu")
    copy = pickle.loads(pickle.dumps(box))
    assert copy is not box and copy.dims.tolist() == [1] and copy.half_range.tolist() == [0.5] and copy.pending
    assert copy._tensors == {}  # tensors are made again on the loading side's device
    assert "pending=True" in repr(copy) and "dims=[1]" in repr(copy)
