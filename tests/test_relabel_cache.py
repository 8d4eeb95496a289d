"""``relabel_max_age``: relabeled manager goals reused for a bounded number of worker updates (RelabelCache)."""

import numpy as np
import pytest
import torch as th

from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.relabel import RelabelCache

ENV = "sb3_hier/PointMass-v0"
TINY = {"net_arch": [16, 16]}


def test_cache_serves_a_goal_only_to_the_same_transition_while_it_is_young():
    cache = RelabelCache(max_age=5)
    shape = (4, 3, 2)
    rows, offsets, serials = np.array([0, 1, 2]), np.array([0, 2, 1]), np.array([10, 11, 12])
    fresh, _ = cache.lookup(rows, offsets, serials, now=0, shape=shape)
    assert not fresh.any()  # nothing stored yet
    goals = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]], dtype=np.float32)
    cache.store(rows, offsets, serials, goals, now=0)

    fresh, cached = cache.lookup(rows, offsets, serials, now=5, shape=shape)
    assert fresh.all()
    np.testing.assert_array_equal(cached, goals)
    # older than max_age worker updates: relabel again
    assert not cache.lookup(rows, offsets, serials, now=6, shape=shape)[0].any()
    # another window offset of the same row is another transition
    assert not cache.lookup(np.array([0]), np.array([1]), np.array([10]), now=1, shape=shape)[0].any()
    # the ring overwrote row 1 (new serial): its old goal must not be served
    overwritten = cache.lookup(np.array([0, 1]), np.array([0, 2]), np.array([10, 15]), now=1, shape=shape)[0]
    assert overwritten.tolist() == [True, False]
    # rows without a serial (buffers saved before serials existed) are never cached
    cache.store(np.array([3]), np.array([0]), np.array([-1]), goals[:1], now=1)
    assert not cache.lookup(np.array([3]), np.array([0]), np.array([-1]), now=1, shape=shape)[0].any()
    # a grown buffer moves its rows: everything cached is dropped
    assert not cache.lookup(rows, offsets, serials, now=1, shape=(8, 3, 2))[0].any()


def _trained(algo=HierarchicalSAC, **kwargs):
    model = algo("MlpPolicy", ENV, learning_starts=100, seed=0, policy_kwargs=TINY, manager_batch_size=32, **kwargs)
    model.learn(300)
    return model


def _count_relabeled_rows(model, monkeypatch):
    """Patch the relabeling's log-likelihood to count how many worker inputs it scores."""
    seen = []
    original = model._relabel_log_likelihood

    def counting(worker_obs, actions):
        seen.append(len(worker_obs))
        return original(worker_obs, actions)

    monkeypatch.setattr(model, "_relabel_log_likelihood", counting)
    return seen


@pytest.mark.parametrize("sliding_windows", [False, True])
def test_a_young_cached_goal_is_reused_and_an_old_one_is_relabeled(monkeypatch, sliding_windows):
    model = _trained(relabel_max_age=10, manager_sliding_windows=sliding_windows)
    model._n_updates += 11  # everything cached during learn() is now too old
    seen = _count_relabeled_rows(model, monkeypatch)
    np.random.seed(1)
    model._manager_gradient_step()
    first = sum(seen)
    assert first == model.manager_batch_size * (model.relabel_samples + 2) * model.manager_period
    # the same draws again, under the same worker: every goal comes from the cache, none is scored
    np.random.seed(1)
    logs = model._manager_gradient_step()
    assert sum(seen) == first
    assert float(logs["relabel_cache_hits"]) == 1.0
    # the same draws after more than max_age worker updates: all relabeled again
    model._n_updates += 11
    np.random.seed(1)
    logs = model._manager_gradient_step()
    assert sum(seen) == 2 * first
    assert float(logs["relabel_cache_hits"]) == 0.0


def test_cached_goals_are_the_ones_the_correction_chose():
    model = _trained(relabel_max_age=10)
    model._n_updates += 11  # everything cached during learn() is now too old
    np.random.seed(3)
    th.manual_seed(5)  # the Gaussian candidates are the step's first torch draws
    model._manager_gradient_step()

    np.random.seed(3)
    rows = model.manager_buffer.sample_rows(model.manager_batch_size)
    data = model.manager_buffer.get(rows)
    th.manual_seed(5)
    expected = model._relabel(data, slice(None)).numpy()  # the worker is unchanged by the manager's step
    serials = model.manager_buffer.row_serials[rows]
    shape = (model.manager_buffer.buffer_size, model.manager_period, 2)
    fresh, cached = model._relabel_cache.lookup(rows, np.zeros_like(rows), serials, model._n_updates, shape)
    assert fresh.all()
    # a row drawn twice is stored twice; the later choice stays
    last = np.array([i == len(rows) - 1 - list(rows[::-1]).index(r) for i, r in enumerate(rows)])
    np.testing.assert_array_equal(cached[last], expected[last])
    assert (np.abs(cached - data.goals.numpy()) > 0).any()  # the correction did change goals: the check has teeth


def test_without_max_age_every_sample_is_relabeled(monkeypatch):
    model = _trained()
    assert model._relabel_cache is None
    seen = _count_relabeled_rows(model, monkeypatch)
    np.random.seed(1)
    model._manager_gradient_step()
    np.random.seed(1)
    logs = model._manager_gradient_step()
    assert seen[0] == seen[1] == model.manager_batch_size * (model.relabel_samples + 2) * model.manager_period
    assert "relabel_cache_hits" not in logs


def test_the_cache_makes_the_manager_step_cheaper_and_hddpg_takes_it(monkeypatch):
    model = _trained(HierarchicalDDPG, relabel_max_age=10**6)
    seen = _count_relabeled_rows(model, monkeypatch)
    model.learn(200, reset_num_timesteps=False)
    full = model.manager_batch_size * (model.relabel_samples + 2) * model.manager_period
    # the buffer holds ~50 segments and every one was relabeled at least once already: almost nothing is scored
    assert sum(seen) < 0.1 * full * len(seen)


def test_max_age_is_saved_and_the_cache_is_not(tmp_path):
    model = _trained(relabel_max_age=7)
    path = tmp_path / "model.zip"
    model.save(path)
    loaded = HierarchicalSAC.load(path, env=model.get_env())
    assert loaded.relabel_max_age == 7
    assert isinstance(loaded._relabel_cache, RelabelCache) and loaded._relabel_cache.max_age == 7
    import zipfile

    with zipfile.ZipFile(path) as archive:
        assert "_relabel_cache" not in archive.read("data").decode()


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"relabel_max_age": -1}, ValueError, "relabel_max_age=-1: must be an integer >= 0"),
        ({"relabel_max_age": 2.5}, TypeError, "relabel_max_age=2.5"),
        ({"relabel_max_age": True}, TypeError, "relabel_max_age=True"),
        ({"relabel_max_age": 100, "relabel": False}, ValueError, "relabel_max_age=100 .*relabel=False"),
    ],
)
def test_bad_max_age_is_refused_at_construction(kwargs, error, match):
    with pytest.raises(error, match=match):
        HierarchicalSAC("MlpPolicy", ENV, policy_kwargs=TINY, **kwargs)
