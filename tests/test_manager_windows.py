"""Manager sliding windows (``manager_kwargs["sliding_windows"]``): c-step windows that start at every env step.

The buffer tests drive a :class:`ManagerSegmentBuffer` through a scripted timeline whose observations name their env
step, so every window can be rebuilt by hand from the timeline (not from the buffer's layout) and compared field by
field. The algorithm tests check the option's wiring, its errors, save/load, and that the windows of a real run carry
the goals the worker really saw.
"""

from collections import Counter
from dataclasses import dataclass

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env

from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.buffers import ManagerSegmentBuffer
from sb3_hier.envs.point import PointMassEnv

ENV_ID = "sb3_hier/PointMass-v0"
DIMS = np.array([1])  # the goal dim: obs[1], a non-linear function of the step, so goal transitions are not trivial


def state(env: int, tick: int) -> np.ndarray:
    """The observation of env ``env`` at step ``tick``: [step id, a quadratic of it]."""
    x = float(tick + 100 * env)
    return np.array([x, 0.5 * x * x - 3.0 * x], dtype=np.float32)


def terminal(env: int, tick: int) -> np.ndarray:
    """The terminal observation after step ``tick`` (differs from the next episode's first observation)."""
    return state(env, tick + 1) + np.float32(0.25)


def reward(env: int, tick: int) -> float:
    return 0.1 * (tick + 1) + 0.01 * env  # already "scaled"; fractional, so a float sum differs from a float32 one


def action(env: int, tick: int) -> np.ndarray:
    return np.array([0.001 * (tick + 100 * env)], dtype=np.float32)


def goal(env: int, tick: int) -> np.ndarray:
    return np.array([7.0 + tick + 0.5 * env], dtype=np.float32)


@dataclass
class Segment:
    """One stored segment of the timeline: env, first step, length, and how it ended."""

    env: int
    start: int
    length: int
    end: str  # "terminated", "truncated" or "" (c steps or a re-plan: the episode goes on)

    @property
    def stop(self) -> int:
        return self.start + self.length


def run_script(
    buf: ManagerSegmentBuffer, ticks: int, episode_ends: list[dict[int, str]], replans: frozenset = frozenset()
) -> list[Segment]:
    """Feed ``buf`` as the algorithm does: all envs step together, each env's segment ends after c steps, at its
    episode end (``episode_ends[env][tick]``) or at a re-plan (``(env, tick)`` in ``replans``).

    :return: the segments in storage order (serial order).
    """
    n_envs, c = buf.n_envs, buf.segment_length
    needs = np.ones(n_envs, dtype=bool)
    starts = np.zeros(n_envs, dtype=int)
    stored = []
    for t in range(ticks):
        obs = np.stack([state(e, t) for e in range(n_envs)])
        need = np.flatnonzero(needs)
        if need.size:
            buf.start_segment(need, obs[need], np.stack([goal(int(e), t) for e in need]))
            starts[need], needs[need] = t, False
        lengths = buf.record_step(
            obs, np.stack([action(e, t) for e in range(n_envs)]), np.array([reward(e, t) for e in range(n_envs)])
        )
        for e in range(n_envs):
            end = episode_ends[e].get(t, "")
            if lengths[e] == c or end or (e, t) in replans:
                buf.end_segment(e, terminal(e, t) if end else state(e, t + 1), end == "terminated", end == "truncated")
                stored.append(Segment(e, int(starts[e]), int(lengths[e]), end))
                needs[e] = True
    return stored


def following(segments: list[Segment], i: int) -> Segment | None:
    """The same env's next segment in the same episode (None after an episode end or when not stored)."""
    seg = segments[i]
    if seg.end:
        return None
    return next((s for s in segments[i + 1 :] if s.env == seg.env), None)


def expected_window(segments: list[Segment], i: int, j: int, c: int) -> dict[str, np.ndarray]:
    """The window at offset j of segment i, from the timeline alone: k steps from step start + j, cut at the end of
    the next segment of the episode (or of this one when there is none)."""
    seg, nxt = segments[i], following(segments, i)
    e, first = seg.env, seg.start + j
    stop = seg.stop if nxt is None else min(first + seg.length, nxt.stop)
    ticks = list(range(first, stop))
    ending = seg if stop == seg.stop else (nxt if stop == nxt.stop else None)  # the segment whose end it reaches
    seg_obs, seg_act, mask = np.zeros((c, 2)), np.zeros((c, 1)), np.zeros(c)
    for n, t in enumerate(ticks):
        seg_obs[n], seg_act[n], mask[n] = state(e, t), action(e, t), 1.0
    ended_episode = ending is not None and ending.end != ""
    return {
        "observations": state(e, first),
        # HIRO's goal transition from the decision at seg.start: g + s_start[dims] − s_first[dims]
        "goals": goal(e, seg.start) + state(e, seg.start)[DIMS] - state(e, first)[DIMS],
        "next_observations": terminal(e, stop - 1) if ended_episode else state(e, stop),
        "dones": np.array([float(ending is not None and ending.end == "terminated")]),
        "rewards": np.array([sum(np.float32(reward(e, t)) for t in ticks)]),
        "segment_observations": seg_obs,
        "segment_actions": seg_act,
        "segment_mask": mask,
    }


def row_of(buf: ManagerSegmentBuffer, serial: int) -> int:
    return int(np.flatnonzero(buf.row_serials == serial)[0])


#: two envs, c = 3. Env 0: an episode terminated after step 6, then one truncated after step 12. Env 1: a re-plan
#: after step 1, an episode truncated after step 5, then one terminated after step 9, then one running past the end.
EPISODE_ENDS = [{6: "terminated", 12: "truncated"}, {5: "truncated", 9: "terminated"}]
REPLANS = frozenset({(1, 1)})


def scripted_buffer(size: int = 64) -> tuple[ManagerSegmentBuffer, list[Segment]]:
    buf = ManagerSegmentBuffer(size, obs_dim=2, goal_dim=1, action_dim=1, segment_length=3, n_envs=2)
    return buf, run_script(buf, 15, EPISODE_ENDS, REPLANS)


def as_numpy(samples) -> dict[str, np.ndarray]:
    return {name: value.numpy() for name, value in samples._asdict().items()}


# ---------------------------------------------------------------------- (a) per-step rewards
def test_per_step_rewards_sum_to_the_segment_reward():
    buf, segments = scripted_buffer()
    n = buf.size()
    assert n == len(segments) > 8
    np.testing.assert_allclose(buf.segment_rewards[:n].sum(axis=1), buf.rewards[:n], rtol=1e-6)
    for i, seg in enumerate(segments):
        row = row_of(buf, i)
        np.testing.assert_allclose(
            buf.segment_rewards[row, : seg.length], [reward(seg.env, t) for t in range(seg.start, seg.stop)]
        )
        assert np.all(buf.segment_rewards[row, seg.length :] == 0.0)  # padding: a window never sums past its steps


# ---------------------------------------------------------------------- (b) links
def test_each_row_links_to_the_same_envs_next_segment_of_the_episode():
    buf, segments = scripted_buffer()
    linked = buf.next_rows(np.arange(buf.size()))
    for i, seg in enumerate(segments):
        nxt = following(segments, i)
        expected = -1 if nxt is None else row_of(buf, segments.index(nxt))
        assert linked[row_of(buf, i)] == expected, (i, seg)
    # the interleaving is real: some link skips the other env's rows, and episode ends (either kind) link nowhere
    rows = np.arange(buf.size())
    assert np.any((linked >= 0) & (linked - rows > 1))
    assert np.all(linked[buf.dones[: buf.size()] == 1.0] == -1)
    # a segment continuing into the next one starts where it stopped
    has = linked >= 0
    np.testing.assert_array_equal(buf.observations[linked[has]], buf.next_observations[rows[has]])


def test_a_link_is_not_made_to_a_row_the_ring_overwrote():
    # size 2, c = 3. t = 0: env 0 re-plans (P, serial 0, row 0), env 1 re-plans (X1, serial 1, row 1); t = 1: env 1
    # re-plans again (X2, serial 2, row 0: P is gone; X1 -> X2 is linked); t = 3: env 0's segment after P ends
    # (D, serial 3, row 1, over X1). D's predecessor P was overwritten: its link must not land on X2, P's row's owner
    buf = ManagerSegmentBuffer(2, obs_dim=2, goal_dim=1, action_dim=1, segment_length=3, n_envs=2)
    segments = run_script(buf, 4, [{}, {}], replans=frozenset({(0, 0), (1, 0), (1, 1)}))
    assert [(s.env, s.start, s.length) for s in segments] == [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 3)]
    assert buf.row_serials.tolist() == [2, 3]
    assert buf.next_rows(np.array([0, 1])).tolist() == [-1, -1]
    # windows of X2 are cut at its own end (its successor X3 is not stored yet)
    window = as_numpy(buf.get_windows(np.array([0]), np.array([0]), DIMS))
    np.testing.assert_array_equal(window["next_observations"][0], state(1, 2))


def test_a_stale_link_reads_as_none():
    buf, segments = scripted_buffer()
    p = row_of(buf, 0)
    q = int(buf.next_rows(np.array([p]))[0])
    assert q >= 0
    buf.row_serials[q] += 1000  # as if the ring had given q's row to another segment
    assert buf.next_rows(np.array([p]))[0] == -1
    window = as_numpy(buf.get_windows(np.array([p]), np.array([1]), DIMS))
    assert window["segment_mask"].sum() == segments[0].length - 1  # cut at p's end
    np.testing.assert_array_equal(window["next_observations"], buf.next_observations[[p]])


def test_reset_pending_breaks_the_link_chain():
    buf = ManagerSegmentBuffer(16, obs_dim=2, goal_dim=1, action_dim=1, segment_length=3, n_envs=1)
    run_script(buf, 3, [{}])  # one full segment, its episode goes on
    buf.reset_pending()  # the env was reset outside an episode end
    run_script(buf, 3, [{}])
    assert buf.size() == 2 and buf.next_rows(np.array([0, 1])).tolist() == [-1, -1]
    run_script(buf, 6, [{}])  # without a reset, consecutive segments link
    assert buf.next_rows(np.array([2, 3])).tolist() == [3, -1]


# ---------------------------------------------------------------------- (c) windows built by hand
def test_windows_match_the_timeline_field_by_field():
    buf, segments = scripted_buffer()
    pairs = [(i, j) for i, seg in enumerate(segments) for j in range(seg.length)]
    rows = np.array([row_of(buf, i) for i, _ in pairs])
    offsets = np.array([j for _, j in pairs])
    got = as_numpy(buf.get_windows(rows, offsets, DIMS))
    for n, (i, j) in enumerate(pairs):
        want = expected_window(segments, i, j, buf.segment_length)
        for name, value in want.items():
            np.testing.assert_allclose(got[name][n], value, rtol=1e-6, atol=1e-5, err_msg=f"{name} of {segments[i]} at j={j}")
    assert all(value.dtype == np.float32 for value in got.values())


def test_windows_spot_values():
    """A few windows written out with the timeline's numbers (env 0: episode 0–6 terminated, 7–12 truncated)."""
    buf, segments = scripted_buffer()

    def window(start, env, j):
        i = next(n for n, s in enumerate(segments) if (s.env, s.start) == (env, start))
        return as_numpy(buf.get_windows(np.array([row_of(buf, i)]), np.array([j]), DIMS))

    # env 0, segment 3..5, j = 2: steps 5, 6; step 6 ended the episode (terminated): cut there
    w = window(3, 0, 2)
    np.testing.assert_allclose(w["segment_observations"][0, :, 0], [5, 6, 0])
    np.testing.assert_allclose(w["next_observations"][0], terminal(0, 6))
    assert w["dones"][0, 0] == 1.0
    np.testing.assert_allclose(w["rewards"][0, 0], 0.6 + 0.7, rtol=1e-6)
    # goal: g_3 + s_3[1] − s_5[1] = 10 + (4.5 − 9) − (12.5 − 15) = 8
    np.testing.assert_allclose(w["goals"][0], [8.0])
    # env 0, segment 0..2, j = 1: steps 1, 2, 3 (into the next segment), next observation s_4, not done
    w = window(0, 0, 1)
    np.testing.assert_allclose(w["segment_observations"][0, :, 0], [1, 2, 3])
    np.testing.assert_allclose(w["next_observations"][0], state(0, 4))
    assert w["dones"][0, 0] == 0.0 and w["segment_mask"][0].tolist() == [1, 1, 1]
    # env 0, segment 10..12 (truncated there), j = 1: cut at the truncation, which is not a terminal state
    w = window(10, 0, 1)
    np.testing.assert_allclose(w["segment_observations"][0, :, 0], [11, 12, 0])
    np.testing.assert_allclose(w["next_observations"][0], terminal(0, 12))
    assert w["dones"][0, 0] == 0.0
    # env 0, segment 7..9, j = 2: steps 9, 10, 11, inside the next segment (10..12): its step 11's successor
    w = window(7, 0, 2)
    np.testing.assert_allclose(w["segment_observations"][0, :, 0], [9, 10, 11])
    np.testing.assert_allclose(w["next_observations"][0], state(0, 12))
    assert w["dones"][0, 0] == 0.0
    # env 1 (obs ids 100 + t): segment 2..4, j = 2: steps 4, 5 reach the next segment's end (5, truncated)
    w = window(2, 1, 2)
    np.testing.assert_allclose(w["segment_observations"][0, :, 0], [104, 105, 0])
    np.testing.assert_allclose(w["next_observations"][0], terminal(1, 5))
    assert w["dones"][0, 0] == 0.0
    # env 1, the re-planned segment 0..1 (k = 2), j = 1: steps 1, 2 (k steps, not c), into the next segment
    w = window(0, 1, 1)
    np.testing.assert_allclose(w["segment_observations"][0, :, 0], [101, 102, 0])
    np.testing.assert_allclose(w["next_observations"][0], state(1, 3))


def test_offsets_outside_the_segment_are_refused():
    buf, segments = scripted_buffer()
    row = row_of(buf, 0)
    for j in (-1, segments[0].length):
        with pytest.raises(ValueError, match="offset"):
            buf.get_windows(np.array([row]), np.array([j]), DIMS)


# ---------------------------------------------------------------------- (d) offset 0 is the stored row
def test_offset_zero_reproduces_the_stored_rows_bit_for_bit():
    buf, _ = scripted_buffer(size=7)  # wrapped: a full ring of mixed lengths, ends and links
    assert buf.full
    rows = np.arange(buf.size())
    plain, window = buf.get(rows), buf.get_windows(rows, np.zeros_like(rows), DIMS)
    for name, value in plain._asdict().items():
        assert value.dtype == getattr(window, name).dtype and th.equal(value, getattr(window, name)), name


def test_sample_windows_draws_a_row_then_an_offset_in_it():
    buf, _ = scripted_buffer()
    np.random.seed(3)
    sampled = buf.sample_windows(500, DIMS)
    np.random.seed(3)
    rows = np.random.randint(0, buf.size(), size=500)
    offsets = np.random.randint(0, buf.segment_lengths[rows])
    for name, value in buf.get_windows(rows, offsets, DIMS)._asdict().items():
        assert th.equal(value, getattr(sampled, name)), name
    # every (row, offset) pair of the buffer is reachable, and only those
    assert {(r, j) for r, j in zip(rows.tolist(), offsets.tolist())} == {
        (r, j) for r in range(buf.size()) for j in range(buf.segment_lengths[r])
    }


# ---------------------------------------------------------------------- (e) the algorithm
def with_windows(tiny_kwargs: dict) -> dict:
    """``tiny_kwargs`` with sliding windows added to its manager options."""
    return {**tiny_kwargs, "manager_kwargs": {**tiny_kwargs["manager_kwargs"], "sliding_windows": True}}


@pytest.mark.parametrize("algo", [HierarchicalSAC, HierarchicalDDPG])
def test_the_manager_trains_on_windows_and_the_option_survives_save_and_load(algo, tiny_kwargs, tmp_path):
    model = algo("MlpPolicy", ENV_ID, **with_windows(tiny_kwargs))
    calls = []
    window_starts = model.manager_buffer.sample_window_starts
    model.manager_buffer.sample_window_starts = lambda *args: calls.append(args) or window_starts(*args)  # type: ignore[method-assign]
    model.manager_buffer.get = None  # type: ignore[assignment]  # the plain transitions must not be read
    model.learn(300)
    assert model._n_manager_updates > 0 and len(calls) == model._n_manager_updates
    assert calls[0][0] == model.manager_config.batch_size == 8
    model.save(tmp_path / "m")
    loaded = algo.load(tmp_path / "m", env=make_vec_env(ENV_ID, n_envs=1))
    assert loaded.manager_config.sliding_windows is True and loaded.manager_kwargs["sliding_windows"] is True
    loaded.learn(100, reset_num_timesteps=False)
    assert loaded._n_manager_updates > model._n_manager_updates


def test_off_by_default_the_plain_sampler_runs(tiny_kwargs):
    model = HierarchicalSAC("MlpPolicy", ENV_ID, **tiny_kwargs)
    assert model.manager_config.sliding_windows is False
    model.manager_buffer.sample_window_starts = None  # type: ignore[assignment]
    model.manager_buffer.get_windows = None  # type: ignore[assignment]
    model.learn(150)
    assert model._n_manager_updates > 0


def test_windows_of_a_real_run_carry_the_goals_the_worker_saw(tiny_kwargs):
    """With two envs and short episodes: links join consecutive segments of one env, and a window's goal is the
    worker's goal at its first step (read back from the worker's buffer, which stores obs ⊕ goal)."""
    env = make_vec_env(PointMassEnv, n_envs=2, env_kwargs={"horizon": 23})
    model = HierarchicalSAC("MlpPolicy", env, **with_windows(tiny_kwargs))
    model.learn(400)
    buf, obs_dim = model.manager_buffer, model.manager_buffer.obs_dim
    rows = np.arange(buf.size())
    linked = buf.next_rows(rows)
    has = linked >= 0
    assert has.sum() > 10 and np.any(buf.dones[rows] == 1.0)
    np.testing.assert_array_equal(buf.observations[linked[has]], buf.next_observations[rows[has]])
    assert np.all(linked[buf.dones[rows] == 1.0] == -1)
    # what the worker saw at every (env, step), keyed by the observation
    seen = model.replay_buffer.observations[: model.replay_buffer.size()].reshape(-1, obs_dim + len(model.goal_dims))
    keys = [row[:obs_dim].tobytes() for row in seen]
    unique = {key for key, count in Counter(keys).items() if count == 1}
    goal_of = {key: row[obs_dim:] for key, row in zip(keys, seen)}
    offsets = np.random.default_rng(0).integers(0, buf.segment_lengths[rows])
    windows = buf.get_windows(rows, offsets, model.goal_box.dims)
    checked = 0
    for n in np.flatnonzero(offsets > 0):
        key = windows.observations[n].numpy().tobytes()
        if key in unique:  # an observation seen twice (with two goals) cannot tell which one was this window's
            np.testing.assert_allclose(windows.goals[n].numpy(), goal_of[key], atol=1e-5)
            checked += 1
    assert checked > 0.9 * np.sum(offsets > 0) > 20


# ---------------------------------------------------------------------- (f) the option's check
@pytest.mark.parametrize("value", [1, 0, "True", None, 1.0])
@pytest.mark.parametrize("algo", [HierarchicalSAC, HierarchicalDDPG])
def test_a_non_bool_is_refused_naming_the_option(algo, value):
    with pytest.raises(TypeError, match=r"manager_kwargs\['sliding_windows'\]=.*True or False"):
        algo("MlpPolicy", ENV_ID, manager_kwargs={"sliding_windows": value})
    assert algo("MlpPolicy", ENV_ID, manager_kwargs={"sliding_windows": np.bool_(True)}).manager_config.sliding_windows


def test_growing_a_wrapped_ring_keeps_every_window_and_link():
    """``grow`` (a resumed run with a larger budget) keeps each stored row's windows bit for bit, oldest first."""
    buf, segments = scripted_buffer(size=8)
    assert buf.full and buf.size() == 8 < len(segments)  # the ring has overwritten its oldest rows
    stored = [s for s in range(len(segments)) if (buf.row_serials == s).any()]
    keys = [(s, j) for s in stored for j in range(segments[s].length)]

    def windows() -> dict[tuple[int, int], dict[str, np.ndarray]]:
        rows = np.array([row_of(buf, s) for s, _ in keys])
        got = as_numpy(buf.get_windows(rows, np.array([j for _, j in keys]), DIMS))
        return {key: {name: value[n] for name, value in got.items()} for n, key in enumerate(keys)}

    before = windows()
    buf.grow(32)
    assert (buf.buffer_size, buf.size(), buf.full) == (32, 8, False)
    assert buf.row_serials[:8].tolist() == stored  # oldest first
    after = windows()
    for key in keys:
        for name in before[key]:
            np.testing.assert_array_equal(after[key][name], before[key][name], err_msg=f"{name} of serial {key}")
    # env 1's episode is still running: its next segment links to its last stored one, at that row's new place
    last = max(s for s in stored if segments[s].env == 1)
    buf.end_segment(1, state(1, 15), terminated=False, truncated=False)
    assert buf.next_rows(np.array([row_of(buf, last)])).tolist() == [8]
    with pytest.raises(ValueError, match="16: the buffer holds up to 32 rows; it only grows"):
        buf.grow(16)
