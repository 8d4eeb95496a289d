"""Skill reuse: a worker that sees part of its input (worker_kwargs["observation_dims"]), copied between models of
envs that share those entries (load_worker), and kept as it is while a new manager learns (trainable=False)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.extractors import ObservationSubset
from sb3_hier.common.log_likelihood import plain_relu_layers, squashed_gaussian_log_prob
from sb3_hier.envs.point import PointMassEnv

SHARED = [0, 1, 2, 3, 4, 5]  # the point mass's own entries; the padding stands for another task's object entries


class Padded(gym.ObservationWrapper):
    """The point mass with ``extra`` more observation entries (random values): a task with its own object entries."""

    def __init__(self, extra: int) -> None:
        env = PointMassEnv()
        super().__init__(env)
        base = env.observation_space
        assert isinstance(base, spaces.Box)
        self.observation_space = spaces.Box(
            np.concatenate([base.low, -np.ones(extra, np.float32)]), np.concatenate([base.high, np.ones(extra, np.float32)])
        )
        self._rng = np.random.default_rng(0)
        self.extra = extra

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return np.concatenate([observation, self._rng.uniform(-1, 1, self.extra)]).astype(np.float32)


@pytest.fixture
def model_of(tiny_kwargs):
    """``model_of(extra, algo=..., worker={...}, **kwargs)``: a tiny hierarchy on the point mass with ``extra``
    padding entries, its worker seeing the point mass's own entries."""

    def make(extra: int, algo=HierarchicalSAC, worker=None, **kwargs):
        worker_kwargs = {"observation_dims": SHARED, **(worker or {})}
        settings = {"goal_dims": [0, 1], "goal_range": 1.0, **tiny_kwargs, **kwargs}
        return algo("MlpPolicy", Padded(extra), worker_kwargs=worker_kwargs, **settings)

    return make


def _worker_actions(model, obs: np.ndarray, goal: np.ndarray) -> np.ndarray:
    with th.no_grad():
        return model.policy.worker_action(th.as_tensor(obs), th.as_tensor(goal), deterministic=True).numpy()


def _inputs(obs_dim: int, n: int = 5, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, (n, obs_dim)).astype(np.float32), rng.uniform(-1, 1, (n, 2)).astype(np.float32)


# ---------------------------------------------------------------------------------------------- observation_dims
@pytest.mark.parametrize("algo", [HierarchicalSAC, HierarchicalDDPG])
def test_the_worker_sees_only_its_observation_dims_and_the_goal(algo, tmp_path, model_of):
    model = model_of(3, algo)
    assert isinstance(model.policy.worker.actor.features_extractor, ObservationSubset)
    obs, goal = _inputs(9)
    actions = _worker_actions(model, obs, goal)
    other_objects = obs.copy()
    other_objects[:, 6:] = -obs[:, 6:]  # entries the worker does not see
    np.testing.assert_array_equal(_worker_actions(model, other_objects, goal), actions)
    moved = obs.copy()
    moved[:, 0] += 0.5  # one it sees
    assert not np.allclose(_worker_actions(model, moved, goal), actions)
    assert not np.allclose(_worker_actions(model, obs, -goal), actions)
    # the manager still sees everything
    with th.no_grad():
        g = model.policy.manager_goal(th.as_tensor(obs), deterministic=True).numpy()
        g2 = model.policy.manager_goal(th.as_tensor(other_objects), deterministic=True).numpy()
    assert not np.allclose(g, g2)
    model.learn(60)  # buffers keep the whole observation; training, hindsight and relabelling run through the subset
    model.save(tmp_path / "model.zip")
    loaded = algo.load(tmp_path / "model.zip", env=Padded(3))
    assert loaded.worker_config.observation_dims == SHARED
    np.testing.assert_allclose(_worker_actions(loaded, other_objects, goal), _worker_actions(model, obs, goal), rtol=1e-6)


def test_observation_dims_errors_name_the_option(model_of):
    for value, error, words in [
        ([9], ValueError, r"observation_dims'\]=\[9\].*\[0, 8\]"),
        ([1, 1], ValueError, r"observation_dims'\]=\[1, 1\].*distinct"),
        ([-1], ValueError, r"observation_dims'\]=\[-1\]"),
        ([], TypeError, r"observation_dims'\]=\[\].*non-empty"),
        ("x", TypeError, r"observation_dims'\]='x'"),
        ([0.5], TypeError, r"observation_dims'\]=\[0.5\].*integer"),
    ]:
        with pytest.raises(error, match=words):
            HierarchicalSAC(
                "MlpPolicy", Padded(3), goal_dims=[0, 1], goal_range=1.0, worker_kwargs={"observation_dims": value}
            )
    with pytest.raises(ValueError, match="features_extractor_class.*observation_dims.*give one"):
        model_of(3, policy_kwargs=dict(net_arch=[16], worker_net_kwargs=dict(features_extractor_class=ObservationSubset)))
    with pytest.raises(TypeError, match=r"trainable'\]=1"):
        model_of(3, worker={"trainable": 1})
    # range() is a sequence of ints, as a user writes it for the Panda robot entries
    assert model_of(3, worker={"observation_dims": range(6)}).worker_config.observation_dims == SHARED


def test_the_log_likelihood_fast_path_reads_the_subset_as_sb3_does(model_of):
    model = model_of(3)
    actor = model.policy.worker.actor
    assert plain_relu_layers(actor) is not None  # the subset does not push the relabelling onto the slow path
    rng = np.random.default_rng(0)
    worker_obs = th.as_tensor(rng.uniform(-1, 1, (300, 11)), dtype=th.float32)
    actions = th.as_tensor(rng.uniform(-0.99, 0.99, (300, 2)), dtype=th.float32)
    with th.no_grad():
        mean, log_std, kwargs = actor.get_action_dist_params(worker_obs)
        expected = actor.action_dist.proba_distribution(mean, log_std, **kwargs).log_prob(actions)
    th.testing.assert_close(squashed_gaussian_log_prob(actor, worker_obs, actions), expected, rtol=1e-4, atol=1e-4)


# ---------------------------------------------------------------------------------------------- load_worker
@pytest.mark.parametrize("form", ["model", "zip", "run folder"])
def test_load_worker_copies_the_worker_between_envs_of_different_sizes(form, tmp_path, model_of):
    source = model_of(2, ent_coef="auto")
    source.learn(80)  # trained: its weights are not the target's initial ones
    (tmp_path / "run").mkdir()
    source.save(tmp_path / "run" / "model.zip")
    given = {"model": source, "zip": tmp_path / "run" / "model", "run folder": tmp_path / "run"}[form]
    target = model_of(4, ent_coef="auto", seed=1)
    manager_before = [p.clone() for p in target.policy.manager.parameters()]
    obs_source, goal = _inputs(8)
    obs_target = np.concatenate([obs_source[:, :6], np.zeros((5, 4), np.float32)], axis=1)  # same robot, other task
    assert not np.allclose(_worker_actions(target, obs_target, goal), _worker_actions(source, obs_source, goal))
    assert target.load_worker(given) is True  # both learn α: it is part of the skill
    np.testing.assert_allclose(_worker_actions(target, obs_target, goal), _worker_actions(source, obs_source, goal), rtol=1e-6)
    th.testing.assert_close(target.policy.worker_ent_coef.value(), source.policy.worker_ent_coef.value())
    for name, tensor in source.policy.worker.critic_target.state_dict().items():
        th.testing.assert_close(target.policy.worker.critic_target.state_dict()[name], tensor)
    for before, after in zip(manager_before, target.policy.manager.parameters()):
        th.testing.assert_close(before, after)  # the manager is the target's own
    target.learn(80)  # and trains afterwards (the fused optimizers hold the same tensors)


def test_a_fixed_entropy_coefficient_stays_the_receiving_models_own(model_of):
    source = model_of(2, ent_coef="auto_0.5")
    target = model_of(4, ent_coef=0.05)
    assert target.load_worker(source) is False
    assert float(target.policy.worker_ent_coef.value()) == pytest.approx(0.05)


def test_load_worker_refuses_workers_of_another_shape(tmp_path, model_of, tiny_kwargs):
    source = model_of(2)
    with pytest.raises(ValueError, match="sees 6 observation entries and 2 goal dims, this model's 9 and 2"):
        HierarchicalSAC("MlpPolicy", Padded(3), goal_dims=[0, 1], goal_range=1.0, **tiny_kwargs).load_worker(source)
    with pytest.raises(ValueError, match="6 observation entries and 2 goal dims, this model's 6 and 3"):
        model_of(3, goal_dims=[0, 1, 2]).load_worker(source)
    with pytest.raises(ValueError, match="differ in size.*same net_arch"):
        model_of(3, policy_kwargs=dict(net_arch=[8, 8])).load_worker(source)
    with pytest.raises(ValueError, match="other networks.*as many layers"):
        model_of(3, policy_kwargs=dict(net_arch=[16])).load_worker(source)
    with pytest.raises(ValueError, match="other networks.*HierarchicalDDPG"):
        model_of(3, HierarchicalDDPG).load_worker(source)
    with pytest.raises(FileNotFoundError, match="neither model.zip nor checkpoint/model.zip"):
        model_of(3).load_worker(tmp_path)
    with pytest.raises(FileNotFoundError, match="no saved model"):
        model_of(3).load_worker(tmp_path / "missing.zip")
    wide = HierarchicalSAC(
        "MlpPolicy",
        gym.wrappers.RescaleAction(Padded(3), np.float32(-2.0), np.float32(2.0)),
        goal_dims=[0, 1],
        goal_range=1.0,
        worker_kwargs={"observation_dims": SHARED},
        **tiny_kwargs,
    )
    with pytest.raises(ValueError, match="acts in"):
        wide.load_worker(source)


# ---------------------------------------------------------------------------------------------- trainable=False
def test_a_kept_worker_does_not_change_while_the_manager_learns(tmp_path, model_of):
    source = model_of(2)
    source.learn(60)
    target = model_of(4, worker={"trainable": False}, seed=1)
    target.load_worker(source)
    worker_before = {k: v.clone() for k, v in target.policy.worker.state_dict().items()}
    manager_before = [p.clone() for p in target.policy.manager.parameters()]
    target.learn(120)
    for name, tensor in target.policy.worker.state_dict().items():
        th.testing.assert_close(tensor, worker_before[name], msg=name)
    assert any(not th.equal(a, b) for a, b in zip(manager_before, target.policy.manager.parameters()))
    assert target._n_manager_updates > 0 and target._n_updates == 0
    target.save(tmp_path / "kept.zip")
    assert HierarchicalSAC.load(tmp_path / "kept.zip").worker_config.trainable is False
    # the same run with a trainable worker does change it (what the test above would miss if nothing trained)
    trained = model_of(4, seed=1)
    trained.load_worker(source)
    trained.learn(120)
    assert any(not th.equal(v, worker_before[k]) for k, v in trained.policy.worker.state_dict().items())
