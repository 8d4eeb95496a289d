"""Algorithms, env ids and hyperparameter files of the experiment tools (rl-zoo3's yml format).

A ``zoo_configs/<algo>.yml`` file maps env ids (plus ``default``) to hyperparameters exactly as rl-zoo3 reads them:
constructor arguments of the algorithm plus rl-zoo3's own keys (``n_timesteps``, ``policy``, ``n_envs``,
``env_kwargs``, ``monitor_kwargs``, ``noise_type``/``noise_std``, ``normalize``). String values of
``policy_kwargs``/``monitor_kwargs`` are Python expressions such as ``"dict(net_arch=[256, 256])"``; here they are
evaluated with no builtins except ``dict``/``list``/``tuple`` and the ``nn``/``th`` modules. ``replay_buffer_class``
names one of SB3's buffers (``HerReplayBuffer`` for flat SAC on a GoalEnv, as in rl-zoo3's ``FetchReach`` entries).
"""

from __future__ import annotations

import ast
import inspect
import json
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3 import DDPG, SAC, HerReplayBuffer
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.torch_layers import CombinedExtractor

from sb3_hier import HierarchicalDDPG, HierarchicalSAC
from sb3_hier.common.critics import LayerNormSACPolicy
from sb3_hier.common.extras import require
from sb3_hier.envs import ENV_SPECS

#: algorithm name on the command line -> class. The flat baselines are SB3's own SAC and DDPG.
ALGOS: dict[str, type[BaseAlgorithm]] = {
    "hsac": HierarchicalSAC,
    "hddpg": HierarchicalDDPG,
    "sac": SAC,
    "ddpg": DDPG,
}

#: keys of an rl-zoo3 hyperparameter entry that are not constructor arguments (consumed by the run machinery).
ZOO_KEYS = frozenset(
    {"n_timesteps", "policy", "n_envs", "env_kwargs", "monitor_kwargs", "noise_type", "noise_std", "normalize"}
)
#: our own run keys beside rl-zoo3's: ``demonstrations`` (expert episodes loaded into the replay buffers; see
#: :mod:`sb3_hier.experiments.demos`) and ``worker_from`` (a hierarchical model or run folder whose worker the new
#: model starts with, ``load_worker``). ``python -m sb3_hier.zoo`` refuses entries that set them.
RUN_KEYS = frozenset({"demonstrations", "worker_from"})

#: constructor arguments the run machinery sets itself (never from a config).
RESERVED_KEYS = frozenset({"env", "seed", "tensorboard_log", "verbose", "device", "_init_setup_model"})

#: where the default ``<algo>.yml`` files are found, first to last: inside the installed package (a regular
#: ``pip install`` ships the repository's top-level ``zoo_configs/`` as ``sb3_hier/zoo_configs``, see pyproject.toml),
#: then in the source checkout that holds this package (editable installs, running from a clone).
CONFIG_DIRS = (Path(__file__).resolve().parents[1] / "zoo_configs", Path(__file__).resolve().parents[2] / "zoo_configs")

#: the folder of the default configs: the first of :data:`CONFIG_DIRS` that exists
DEFAULT_CONFIG_DIR = next((d for d in CONFIG_DIRS if d.is_dir()), CONFIG_DIRS[-1])


#: ``replay_buffer_class`` names a config may give (rl-zoo3 evaluates the same names in its own module)
REPLAY_BUFFER_CLASSES: dict[str, type[ReplayBuffer]] = {
    "HerReplayBuffer": HerReplayBuffer,
    "DictReplayBuffer": DictReplayBuffer,
    "ReplayBuffer": ReplayBuffer,
}


class ConfigError(ValueError):
    """A bad algorithm, env id, config file or hyperparameter; the message lists the valid choices."""


def _listing(values: Iterable[str]) -> str:
    return ", ".join(sorted(values))


def check_algo(algo: str) -> type[BaseAlgorithm]:
    """Return the class of ``algo``.

    :param algo: one of :data:`ALGOS`.
    :raises ConfigError: on an unknown name, listing the valid ones.
    """
    if algo not in ALGOS:
        raise ConfigError(f"--algo {algo!r}: unknown algorithm; valid: {_listing(ALGOS)}")
    return ALGOS[algo]


def registered_env_ids() -> list[str]:
    """The env ids registered by sb3_hier (``sb3_hier/...``)."""
    return sorted(ENV_SPECS)


def check_env_id(env_id: str) -> str:
    """Check that ``env_id`` is registered with gymnasium.

    :param env_id: a gymnasium id, e.g. ``sb3_hier/PandaReach-v0``.
    :raises ConfigError: when it is not registered, listing sb3_hier's ids.
    """
    from gymnasium.envs.registration import registry

    if env_id not in registry:
        raise ConfigError(f"--env {env_id!r}: not a registered env id; sb3_hier's ids: {_listing(registered_env_ids())}")
    return env_id


def constructor_keys(cls: type[BaseAlgorithm]) -> set[str]:
    """Keyword arguments accepted by ``cls`` (following ``**kwargs`` up the class hierarchy)."""
    keys: set[str] = set()
    for klass in cls.__mro__:
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        params = inspect.signature(init).parameters
        keys.update(n for n, p in params.items() if p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL) and n != "self")
        if not any(p.kind == p.VAR_KEYWORD for p in params.values()):
            break
    return keys


def valid_keys(algo: str) -> set[str]:
    """Hyperparameter keys a config or ``--hparam`` may set for ``algo``."""
    keys = (constructor_keys(check_algo(algo)) | ZOO_KEYS | RUN_KEYS) - RESERVED_KEYS
    return keys - {"noise_type", "noise_std"} if algo in ("hsac", "hddpg") else keys


def config_file(algo: str, config: str | Path | None = None) -> Path:
    """The hyperparameter file: ``config`` if given, else ``<algo>.yml`` in :data:`DEFAULT_CONFIG_DIR`.

    :param algo: algorithm name.
    :param config: path of a yml file, or None; a missing ``zoo_configs/...`` path is looked up in the shipped configs.
    :raises ConfigError: when the file does not exist.
    """
    if config is not None:
        path = Path(config)
        if not path.is_file() and not path.is_absolute() and path.parts[:1] == ("zoo_configs",):
            # the repository-relative names the docs use (zoo_configs/table1/hsac.yml) also work outside a clone,
            # from the copy a regular install ships
            shipped = DEFAULT_CONFIG_DIR.joinpath(*path.parts[1:])
            if shipped.is_file():
                return shipped
        if not path.is_file():
            raise ConfigError(f"--config {str(path)!r}: no such file")
        return path
    path = DEFAULT_CONFIG_DIR / f"{algo}.yml"
    if not path.is_file():
        looked = " and ".join(repr(str(d / f"{algo}.yml")) for d in CONFIG_DIRS)
        raise ConfigError(
            f"no default config for {algo!r}: looked for {looked} (a regular install ships them in sb3_hier/zoo_configs; "
            "reinstall sb3-hier, or pass --config path/to/<algo>.yml)"
        )
    return path


def load_config(algo: str, env_id: str, config: str | Path | None = None) -> dict[str, Any]:
    """The hyperparameters of ``algo`` on ``env_id`` from an rl-zoo3-format file (the env's entry, else ``default``).

    :param algo: algorithm name.
    :param env_id: env id (the key looked up in the file).
    :param config: the file (default ``zoo_configs/<algo>.yml``); ``.yml``/``.yaml`` or a ``.py`` defining ``hyperparams``.
    :return: a copy of the entry (raw values, strings not yet evaluated).
    :raises ConfigError: on a missing entry or an unknown key.
    """
    path = config_file(algo, config)
    if path.suffix == ".py":
        scope: dict[str, Any] = {}
        exec(compile(path.read_text(), str(path), "exec"), scope)
        table = scope.get("hyperparams")
    else:
        with require("zoo", feature=f"reading {path.name}"):
            import yaml

        table = yaml.safe_load(path.read_text())
    if not isinstance(table, Mapping):
        raise ConfigError(f"--config {str(path)!r}: expected a mapping env id -> hyperparameters")
    if env_id in table:
        entry = table[env_id]
    elif "default" in table:
        entry = table["default"]
    else:
        raise ConfigError(f"--config {str(path)!r}: no entry for {env_id!r} and no 'default'; entries: {_listing(table)}")
    entry = dict(entry or {})
    check_keys(algo, entry, source=f"--config {str(path)!r} [{env_id if env_id in table else 'default'}]")
    return entry


def check_keys(algo: str, hyperparams: Mapping[str, Any], source: str) -> None:
    """Raise when ``hyperparams`` holds a key ``algo`` does not take.

    :param algo: algorithm name.
    :param hyperparams: the keys to check.
    :param source: where they came from, for the message.
    :raises ConfigError: naming the key and listing the valid ones.
    """
    valid = valid_keys(algo)
    for key in hyperparams:
        group, dot, option = key.partition(".")
        if dot and group in valid and group in LEVEL_OPTIONS:
            options = LEVEL_OPTIONS[group]()
            if option not in options:
                raise ConfigError(f"{source}: {key!r}: {group} has no option {option!r}; valid: {_listing(options)}")
        elif key not in valid:
            raise ConfigError(f"{source}: unknown hyperparameter {key!r} for --algo {algo}; valid: {_listing(valid)}")


def _level_options(config_class_name: str) -> Callable[[], set[str]]:
    def options() -> set[str]:
        import dataclasses

        from sb3_hier.common import config as level_config

        return {f.name for f in dataclasses.fields(getattr(level_config, config_class_name))}

    return options


#: the dict-valued arguments whose single options ``--hparam GROUP.OPTION=VALUE`` sets (merged, not replaced)
LEVEL_OPTIONS: dict[str, Callable[[], set[str]]] = {
    "manager_kwargs": _level_options("ManagerConfig"),
    "worker_kwargs": _level_options("WorkerConfig"),
}


def merge_overrides(hyperparams: dict[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``hyperparams`` with ``overrides`` applied: ``manager_kwargs.gradient_steps=-1`` sets one option of the
    config's ``manager_kwargs`` and keeps its others; any other key replaces the config's value.

    :param hyperparams: a config entry (not modified).
    :param overrides: checked overrides (:func:`check_keys`).
    :return: the merged entry.
    """
    merged = dict(hyperparams)
    for key, value in overrides.items():
        group, dot, option = key.partition(".")
        if dot and group in LEVEL_OPTIONS:
            merged[group] = {**(merged.get(group) or {}), option: value}
        else:
            merged[key] = value
    return merged


# YAML / JSON spellings of the three constants: ``--env-kwarg continuing_task=true`` must not arrive as the string "true"
_CONSTANT_SPELLINGS = {"true": True, "false": False, "null": None, "none": None}


def parse_value(text: str) -> Any:
    """A ``--hparam`` / ``--env-kwarg`` value: a Python literal (``1e-4``, ``[64, 64]``, ``None``, ``'auto'``), else JSON
    (``true``, ``[true, null]``), else a constant in any case (``TRUE``, ``Null``), else the bare string."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        pass
    try:  # JSON containers with JSON constants: '{"continuing_task": true}', '[true, null]'
        return json.loads(text)
    except ValueError:
        return _CONSTANT_SPELLINGS.get(text.lower(), text)


def parse_key_values(items: Iterable[str] | None, flag: str, example: str = "") -> dict[str, Any]:
    """Parse ``key=value`` command-line strings (``--hparam``, ``--env-kwarg``), values with :func:`parse_value`.

    :param items: the strings (``None`` = none).
    :param flag: the option's name, for the message.
    :param example: an example item shown in the message.
    :raises ConfigError: on a malformed item.
    """
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            hint = f", e.g. {example}" if example else ""
            raise ConfigError(f"{flag} {item!r}: expected key=value{hint}")
        out[key] = parse_value(value.strip())
    return out


def parse_overrides(items: Iterable[str], algo: str) -> dict[str, Any]:
    """Parse ``--hparam key=value`` strings and check the keys against the algorithm.

    :param items: the strings.
    :param algo: algorithm name (keys are checked against it).
    :raises ConfigError: on a malformed item or an unknown key.
    """
    out = parse_key_values(items, "--hparam", example="learning_rate=1e-4")
    check_keys(algo, out, source="--hparam")
    return out


def _evaluate_expression(key: str, value: Any) -> Any:
    """Evaluate an rl-zoo3 string expression (``"dict(net_arch=[256, 256])"``) with a minimal namespace."""
    if not isinstance(value, str):
        return value
    import torch as th
    from torch import nn

    try:
        tree = ast.parse(value, mode="eval")
    except SyntaxError as e:
        raise ConfigError(f"{key}={value!r}: not a Python expression ({e.msg})") from e
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_"):
            raise ConfigError(f"{key}={value!r}: private attributes are not allowed")
    namespace = {"__builtins__": {}, "dict": dict, "list": list, "tuple": tuple, "nn": nn, "th": th, "torch": th}
    try:
        return eval(compile(tree, "<config>", "eval"), namespace)
    except Exception as e:
        raise ConfigError(f"{key}={value!r}: cannot evaluate ({type(e).__name__}: {e})") from e


def resolve(algo: str, hyperparams: Mapping[str, Any], action_dim: int | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
    """Split a config entry into constructor kwargs and run settings, turning strings into objects.

    :param algo: algorithm name.
    :param hyperparams: config entry with overrides applied.
    :param action_dim: the env's action size (needed for ``noise_type``).
    :return: ``(model_kwargs, run_settings)``; run settings hold ``n_timesteps``, ``n_envs``, ``env_kwargs``,
        ``monitor_kwargs``, ``policy``, ``demonstrations``, ``worker_from``.
    :raises ConfigError: on a bad value.
    """
    check_keys(algo, hyperparams, source="config")
    hp = merge_overrides({}, hyperparams)  # "manager_kwargs.gradient_steps" -> manager_kwargs["gradient_steps"]
    run: dict[str, Any] = {
        "n_timesteps": hp.pop("n_timesteps", None),
        "n_envs": int(hp.pop("n_envs", 1)),
        "env_kwargs": dict(_evaluate_expression("env_kwargs", hp.pop("env_kwargs", None)) or {}),
        "monitor_kwargs": dict(_evaluate_expression("monitor_kwargs", hp.pop("monitor_kwargs", None)) or {}),
        "policy": hp.pop("policy", "MlpPolicy"),
        "demonstrations": _evaluate_expression("demonstrations", hp.pop("demonstrations", None)),
        "worker_from": hp.pop("worker_from", None),
    }
    if run["worker_from"] is not None and not algo.startswith("h"):
        raise ConfigError(f"worker_from={run['worker_from']!r}: only the hierarchies (hsac, hddpg) have a worker, not {algo}")
    if hp.pop("normalize", False):
        raise ConfigError("normalize: VecNormalize is not supported by the experiment tools (sub-goals are raw obs changes)")
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        if key in hp:
            hp[key] = _evaluate_expression(key, hp[key])
    if isinstance(hp.get("replay_buffer_class"), str):
        name = hp["replay_buffer_class"]
        if name not in REPLAY_BUFFER_CLASSES:
            valid = _listing(REPLAY_BUFFER_CLASSES)
            raise ConfigError(f"replay_buffer_class={name!r}: not one of SB3's buffers; valid: {valid}")
        hp["replay_buffer_class"] = REPLAY_BUFFER_CLASSES[name]
    if isinstance(hp.get("train_freq"), list):
        hp["train_freq"] = tuple(hp["train_freq"])
    noise_type, noise_std = hp.pop("noise_type", None), hp.pop("noise_std", None)
    if noise_type is not None:
        if algo.startswith("h"):
            raise ConfigError(f"noise_type={noise_type!r}: not for --algo {algo}; use action_noise_std")
        if action_dim is None:
            raise ConfigError("noise_type needs the env's action size")
        std = float(0.1 if noise_std is None else noise_std) * np.ones(action_dim)
        noises = {"normal": NormalActionNoise, "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}
        if noise_type not in noises:
            raise ConfigError(f"noise_type={noise_type!r}: valid: {_listing(noises)}")
        hp["action_noise"] = noises[noise_type](np.zeros(action_dim), std)
    return hp, run


def policy_for(algo: str, policy: Any, model_kwargs: dict[str, Any]) -> Any:
    """The policy a config's ``policy`` names, with the LayerNorm critic where ``policy_kwargs`` asks for one.

    SB3's flat ``SACPolicy`` takes no ``layer_norm``; for ``--algo sac`` a ``layer_norm`` in ``policy_kwargs`` selects
    :class:`~sb3_hier.common.critics.LayerNormSACPolicy` (``MultiInputPolicy``: with SB3's ``CombinedExtractor``). The
    hierarchies take it in their own policy kwargs. For ``MultiInputPolicy`` it sets ``features_extractor_class`` in
    ``model_kwargs["policy_kwargs"]`` (unless given).

    :raises ConfigError: ``layer_norm`` for DDPG, or beside a policy other than ``MlpPolicy`` / ``MultiInputPolicy``.
    """
    if "layer_norm" not in (model_kwargs.get("policy_kwargs") or {}) or algo.startswith("h"):
        return policy
    if algo != "sac":
        raise ConfigError(f"policy_kwargs['layer_norm']: --algo {algo} has no LayerNorm critic (sac and hsac have)")
    if policy == "MlpPolicy":
        return LayerNormSACPolicy
    if policy == "MultiInputPolicy":
        model_kwargs["policy_kwargs"].setdefault("features_extractor_class", CombinedExtractor)
        return LayerNormSACPolicy
    raise ConfigError(f"policy_kwargs['layer_norm'] with policy={policy!r}: only MlpPolicy or MultiInputPolicy")
