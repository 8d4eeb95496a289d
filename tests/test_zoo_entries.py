"""Every entry of every shipped zoo config builds its model on its env and trains a few steps.

Each entry goes through the same path as ``sb3-hier train`` (load the entry, resolve it into constructor kwargs and
env kwargs), with a tiny budget: the warm-up is cut to a few steps so that both levels take gradient steps, and
the replay buffers to what the steps fill. Everything else — networks, schedules, goal boxes, env kwargs — is the
entry's own, so a key the algorithm no longer takes, a bad value or an env kwarg the env refuses fails here.
"""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
import yaml
from gymnasium.wrappers import TimeLimit
from stable_baselines3 import HerReplayBuffer

from sb3_hier.common.demo_buffers import load_demonstrations
from sb3_hier.common.demonstrations import collect_demonstrations
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.demos import DemoSettings

CONFIG_FILES = sorted(cfg.DEFAULT_CONFIG_DIR.rglob("*.yml"))
ENTRIES = [(path, env_id) for path in CONFIG_FILES for env_id in yaml.safe_load(path.read_text()) if env_id != "default"]
STEPS = 40


def _algo(path: Path) -> str:
    return path.stem


@pytest.mark.parametrize(("path", "env_id"), ENTRIES, ids=[f"{p.relative_to(cfg.DEFAULT_CONFIG_DIR)}:{e}" for p, e in ENTRIES])
def test_zoo_entry_builds_and_trains(path, env_id):
    algo = _algo(path)
    hyperparams = cfg.load_config(algo, env_id, path)
    probe_kwargs = dict(cfg._evaluate_expression("env_kwargs", hyperparams.get("env_kwargs")) or {})
    env = gym.make(env_id, **probe_kwargs)
    action_dim = int(np.prod(env.action_space.shape))
    model_kwargs, run = cfg.resolve(algo, hyperparams, action_dim=action_dim)
    assert run["env_kwargs"] == probe_kwargs
    model_kwargs.update(learning_starts=STEPS // 2, buffer_size=1000, batch_size=8)
    if model_kwargs.get("replay_buffer_class") is HerReplayBuffer:
        # SB3's HerReplayBuffer samples finished episodes only: cut them short enough to end before training starts
        env = TimeLimit(env, max_episode_steps=STEPS // 4)
    if algo.startswith("h"):
        model_kwargs["manager_kwargs"] = {**(model_kwargs.get("manager_kwargs") or {}), "batch_size": 2, "buffer_size": 100}
        if model_kwargs.get("goal_range", "auto") == "auto" and getattr(env.unwrapped, "goal_spec", None) is None:
            model_kwargs["goal_range"] = 1.0  # an inferred range needs a 500-step warm-up; the entry's own is used elsewhere
    layer_norm = bool((model_kwargs.get("policy_kwargs") or {}).get("layer_norm"))  # read before the model sees it
    model = cfg.ALGOS[algo](cfg.policy_for(algo, run["policy"], model_kwargs), env, seed=0, **model_kwargs)
    if layer_norm:  # the entry's LayerNorm reaches every critic
        levels = [model.policy.manager, model.policy.worker] if algo.startswith("h") else [model.policy]
        assert all(any(isinstance(m, th.nn.LayerNorm) for m in level.critic.modules()) for level in levels)
    callbacks = []
    settings = DemoSettings.from_value(run["demonstrations"])
    if settings is not None:  # one recorded expert episode stands in for the entry's demonstrations
        load_demonstrations(model, collect_demonstrations(env, 1, action_noise=settings.action_noise), settings.demo_fraction)
        callbacks = settings.callbacks()
    model.learn(STEPS, callback=callbacks)
    assert model.num_timesteps == STEPS
    kept_worker = algo.startswith("h") and not model.worker_config.trainable  # only the manager trains
    assert model._n_manager_updates > 0 if kept_worker else model._n_updates > 0
    env.close()


def test_every_shipped_config_file_has_entries():
    assert {p.name for p in CONFIG_FILES} >= {"hsac.yml", "hddpg.yml", "sac.yml", "ddpg.yml"}
    assert len(ENTRIES) > 40
