"""``sb3-hier demos``: record the scripted expert into a demonstration file, describe one, and the ``demonstrations``
entry of a training config.

A config entry (rl-zoo3 yml) may carry ``demonstrations: "dict(episodes=100, action_noise=0.1, demo_fraction=0.25)"``:
``sb3-hier train`` then records that many expert episodes into ``<run>/demonstrations.hdf5`` (or reads ``path=...``)
and loads them into the model's replay buffers before learning (:func:`~sb3_hier.common.demo_buffers.
load_demonstrations`); ``bc_weight=w`` adds the Q-filtered behaviour-cloning loss. A resumed run finds the
demonstrations in its checkpointed buffers.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sb3_hier.common.behaviour_cloning import BehaviourCloning
from sb3_hier.common.demo_buffers import load_demonstrations
from sb3_hier.common.demonstrations import collect_demonstrations, read_demonstrations, write_demonstrations
from sb3_hier.experiments.common import make_env

#: the file a run's recorded demonstrations are written to, inside the run folder
DEMO_FILE = "demonstrations.hdf5"
#: first reset seed of recorded demonstrations: apart from the training envs' seeds and the evaluation episodes'
#: (10 000 + k), so no evaluation episode starts where a demonstration did
DEMO_SEED = 20_000


@dataclass(frozen=True)
class DemoSettings:
    """The ``demonstrations`` entry of a config.

    :param path: an existing file to load (None: record ``episodes`` with the scripted expert).
    :param episodes: episodes to record, or the most to read from ``path``.
    :param action_noise: Gaussian noise on the expert's actions, as a fraction of the action half-range.
    :param seed: reset seed of the first recorded episode.
    :param demo_fraction: share of each minibatch drawn from the demonstrations.
    :param successful_only: keep only the episodes that end in success.
    :param bc_weight: weight of the Q-filtered behaviour-cloning loss
        (:class:`~sb3_hier.common.behaviour_cloning.BehaviourCloning`; 0: none).
    :param bc_q_filter: apply the Q-filter to the behaviour cloning (False: clone every demo row).
    :param action_margin: keep the stored demo actions this far inside the bounds
        (:func:`~sb3_hier.common.demo_buffers.load_demonstrations`).
    """

    path: str | None = None
    episodes: int = 100
    action_noise: float = 0.0
    seed: int = DEMO_SEED
    demo_fraction: float = 0.25
    successful_only: bool = False
    bc_weight: float = 0.0
    bc_q_filter: bool = True
    action_margin: float = 0.0

    @classmethod
    def from_value(cls, value: Any) -> DemoSettings | None:
        """Check a config's ``demonstrations`` value (a mapping, or None for none).

        :raises ValueError: on an unknown key or a bad value, naming it and what is allowed.
        """
        if value is None:
            return None
        if not isinstance(value, Mapping):
            raise ValueError(f"demonstrations={value!r}: expected a mapping such as dict(episodes=100, demo_fraction=0.25)")
        allowed = sorted(cls.__dataclass_fields__)
        unknown = sorted(set(value) - set(allowed))
        if unknown:
            raise ValueError(f"demonstrations: unknown keys {unknown}; allowed: {allowed}")
        settings = cls(**value)
        if isinstance(settings.episodes, bool) or not isinstance(settings.episodes, int) or settings.episodes < 1:
            raise ValueError(f"demonstrations['episodes']={settings.episodes!r}: must be an int >= 1")
        if not isinstance(settings.action_noise, (int, float)) or not 0 <= settings.action_noise <= 1:
            raise ValueError(f"demonstrations['action_noise']={settings.action_noise!r}: must be a number in [0, 1]")
        if not isinstance(settings.demo_fraction, (int, float)) or not 0 <= settings.demo_fraction < 1:
            raise ValueError(f"demonstrations['demo_fraction']={settings.demo_fraction!r}: must be a number in [0, 1)")
        if not isinstance(settings.bc_q_filter, bool):
            raise ValueError(f"demonstrations['bc_q_filter']={settings.bc_q_filter!r}: must be True or False")
        if not isinstance(settings.action_margin, (int, float)) or not 0 <= settings.action_margin < 1:
            raise ValueError(f"demonstrations['action_margin']={settings.action_margin!r}: must be a number in [0, 1)")
        if isinstance(settings.bc_weight, bool) or not isinstance(settings.bc_weight, (int, float)) or settings.bc_weight < 0:
            raise ValueError(f"demonstrations['bc_weight']={settings.bc_weight!r}: must be a number >= 0")
        return settings

    def callbacks(self) -> list[Any]:
        """The training callbacks these settings ask for (behaviour cloning when ``bc_weight > 0``)."""
        return [BehaviourCloning(self.bc_weight, q_filter=self.bc_q_filter)] if self.bc_weight > 0 else []


def record(
    env_id: str,
    out: str | Path,
    episodes: int,
    env_kwargs: dict[str, Any] | None = None,
    action_noise: float = 0.0,
    seed: int = DEMO_SEED,
    successful_only: bool = False,
) -> dict[str, Any]:
    """Record the scripted expert in ``env_id`` and write the episodes to ``out`` (robomimic's hdf5 layout).

    :param env_id: a Panda env id (the scripted expert drives those).
    :param out: the hdf5 file.
    :param episodes: episodes to run.
    :param env_kwargs: env constructor kwargs (use the ones the model will learn with).
    :param action_noise: Gaussian noise on the expert's actions, fraction of the action half-range.
    :param seed: reset seed of the first episode.
    :param successful_only: write only the episodes that end in success.
    :return: a summary (:func:`describe`).
    """
    env = make_env(env_id, env_kwargs)
    try:
        recorded = collect_demonstrations(env, episodes, action_noise=action_noise, seed=seed)
        kept = [e for e in recorded if e.success] if successful_only else recorded
        if not kept:
            raise ValueError(f"none of the {episodes} expert episodes in {env_id} succeeded; nothing to write")
        write_demonstrations(out, kept, env, env_id, env_kwargs)
    finally:
        env.close()
    summary = describe(out, env_id, env_kwargs)
    summary["recorded_episodes"] = len(recorded)
    return summary


def describe(path: str | Path, env_id: str, env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """Episodes, transitions, success rate and mean return of a demonstration file, read against ``env_id``."""
    env = make_env(env_id, env_kwargs)
    try:
        episodes = read_demonstrations(path, env)
    finally:
        env.close()
    return {
        "file": str(path),
        "episodes": len(episodes),
        "transitions": int(sum(len(e) for e in episodes)),
        "success_rate": float(np.mean([e.success for e in episodes])),
        "mean_return": float(np.mean([e.rewards.sum() for e in episodes])),
        "mean_length": float(np.mean([len(e) for e in episodes])),
    }


def add_to_model(model: Any, settings: DemoSettings, out: Path, env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The ``demonstrations`` entry of a run: record (once, into ``out``/``demonstrations.hdf5``) or read, then load.

    :return: a summary for the run's ``run.json``.
    """
    if settings.path is not None:
        path = Path(settings.path)
        summary = describe(path, env_id, env_kwargs)
    else:
        path = out / DEMO_FILE
        if path.is_file():
            summary = describe(path, env_id, env_kwargs)
        else:
            summary = record(
                env_id, path, settings.episodes, env_kwargs, settings.action_noise, settings.seed, settings.successful_only
            )
    summary["loaded_transitions"] = load_demonstrations(
        model, path, settings.demo_fraction, max_episodes=settings.episodes, action_margin=settings.action_margin
    )
    summary["demo_fraction"] = settings.demo_fraction
    return summary
