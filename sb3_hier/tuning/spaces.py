"""Search spaces: one Optuna sampler function per algorithm, registered in :data:`SEARCH_SPACES`.

Each sampler has rl-zoo3's signature ``sample(trial, n_actions, n_envs, additional_args) -> hyperparameters`` and
suggests *raw* parameters (``one_minus_gamma``, ``net_arch="medium"``, ...), which its converter
``convert(params, additional_args=None)`` turns into constructor arguments (``gamma``, ``policy_kwargs``, ...). The
converter alone rebuilds the hyperparameters of a stored trial from ``trial.params`` (rl-zoo3's
``HYPERPARAMS_CONVERTER``; our best-params export).

``additional_args`` (all optional):

- ``fixed``: hyperparameter names held fixed by the user (``--hparam``); their raw parameters are not suggested.
- ``goal_ranges``: the env's ``goal_spec.ranges``; HierarchicalSAC/DDPG then search a scale of them
  (``goal_range = scale × ranges``). Without it (e.g. under rl-zoo3, which does not pass the env) the goal range
  stays ``"auto"``.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from sb3_hier.common.extras import require

if TYPE_CHECKING:  # only in annotations: the parsers of `sb3-hier` import this module without optuna installed
    import optuna

#: pruners and samplers of ``sb3-hier tune`` (built by :mod:`sb3_hier.tuning.study`)
PRUNERS = ("median", "hyperband", "none")
SAMPLERS = ("tpe", "random")

#: named network sizes (both levels of a hierarchical policy use the same ``net_arch``)
NET_ARCHS: dict[str, list[int]] = {"tiny": [16, 16], "small": [64, 64], "medium": [256, 256], "big": [400, 300]}

#: raw parameter -> the hyperparameter it sets (a raw parameter is not suggested when that hyperparameter is fixed)
RAW_TO_KEY: dict[str, str] = {
    "one_minus_gamma": "gamma",
    "net_arch": "policy_kwargs",
    "ent_coef_mode": "ent_coef",
    "ent_coef_value": "ent_coef",
    "goal_range_scale": "goal_range",
    "relabel_mode": "manager_kwargs.relabel_threshold",
    "manager_learning_rate": "manager_kwargs.learning_rate",
    "manager_batch_size": "manager_kwargs.batch_size",
    "manager_reward_scale": "manager_kwargs.reward_scale",
    "intrinsic_reward_scale": "worker_kwargs.intrinsic_reward_scale",
}

#: raw parameters that set one option of a level (``manager_kwargs`` / ``worker_kwargs``)
_LEVEL_RAW = ("manager_learning_rate", "manager_batch_size", "manager_reward_scale", "intrinsic_reward_scale")

SamplerFn = Callable[..., dict[str, Any]]
ConverterFn = Callable[..., dict[str, Any]]


@dataclass(frozen=True)
class SearchSpace:
    """The search space of one algorithm.

    :param sample: suggests raw parameters on a trial and returns the hyperparameters (rl-zoo3 signature).
    :param convert: raw parameters (``trial.params``) -> hyperparameters.
    :param description: one line per searched hyperparameter, for the docs and ``--help``.
    """

    sample: SamplerFn
    convert: ConverterFn
    description: tuple[str, ...]


class _Suggest:
    """``trial.suggest_*`` that skips parameters whose hyperparameter is fixed."""

    def __init__(self, trial: optuna.Trial, additional_args: Mapping[str, Any] | None) -> None:
        self.trial = trial
        self.fixed: Collection[str] = frozenset((additional_args or {}).get("fixed", ()))

    def wanted(self, raw: str) -> bool:
        return RAW_TO_KEY.get(raw, raw) not in self.fixed

    def float(self, raw: str, low: float, high: float, log: bool = False) -> None:
        if self.wanted(raw):
            self.trial.suggest_float(raw, low, high, log=log)

    def categorical(self, raw: str, choices: Sequence[Any]) -> None:
        if self.wanted(raw):
            self.trial.suggest_categorical(raw, list(choices))


def _goal_ranges(additional_args: Mapping[str, Any] | None) -> list[float] | None:
    ranges = (additional_args or {}).get("goal_ranges")
    return None if ranges is None else [float(r) for r in ranges]


def _common_offpolicy(s: _Suggest) -> None:
    s.float("learning_rate", 1e-5, 3e-3, log=True)
    s.categorical("batch_size", [64, 128, 256, 512])
    s.float("one_minus_gamma", 1e-3, 0.05, log=True)
    s.categorical("net_arch", list(NET_ARCHS))


def _hierarchy(s: _Suggest, goal_ranges: list[float] | None) -> None:
    s.categorical("manager_period", [5, 10, 20])
    s.float("manager_learning_rate", 1e-5, 3e-3, log=True)
    s.categorical("manager_batch_size", [64, 128, 256])
    if goal_ranges is not None:
        s.float("goal_range_scale", 0.5, 2.0, log=True)
    s.float("intrinsic_reward_scale", 0.1, 10.0, log=True)
    s.float("manager_reward_scale", 0.01, 1.0, log=True)
    s.categorical("relabel_mode", ["argmax", "threshold"])
    if s.wanted("relabel_mode") and s.trial.params.get("relabel_mode") == "threshold":
        s.trial.suggest_float("relabel_threshold", -10.0, 2.0)


def _entropy(s: _Suggest) -> None:
    s.categorical("ent_coef_mode", ["fixed", "auto"])
    if s.wanted("ent_coef_mode") and s.trial.params.get("ent_coef_mode") == "fixed":
        s.trial.suggest_float("ent_coef_value", 0.01, 0.5, log=True)


def _convert_common(params: Mapping[str, Any], out: dict[str, Any]) -> None:
    # a level's option comes out as "manager_kwargs.learning_rate": merged into the config's manager_kwargs
    for key in ("learning_rate", "batch_size", "tau", "manager_period", "action_noise_std", "noise_std", *_LEVEL_RAW):
        if key in params:
            out[RAW_TO_KEY.get(key, key)] = params[key]
    if "one_minus_gamma" in params:
        out["gamma"] = 1.0 - float(params["one_minus_gamma"])
    if "net_arch" in params:
        name = params["net_arch"]
        if name not in NET_ARCHS:
            raise ValueError(f"net_arch={name!r}: valid: {', '.join(NET_ARCHS)}")
        out["policy_kwargs"] = {"net_arch": list(NET_ARCHS[name])}
    if "ent_coef_mode" in params:
        out["ent_coef"] = "auto" if params["ent_coef_mode"] == "auto" else float(params["ent_coef_value"])
    if "relabel_mode" in params:
        threshold = None if params["relabel_mode"] == "argmax" else float(params["relabel_threshold"])
        out[RAW_TO_KEY["relabel_mode"]] = threshold


def _convert_goal_range(params: Mapping[str, Any], additional_args: Mapping[str, Any] | None, out: dict[str, Any]) -> None:
    ranges = _goal_ranges(additional_args)
    if "goal_range_scale" in params and ranges is not None:
        out["goal_range"] = [round(float(params["goal_range_scale"]) * r, 6) for r in ranges]


def convert_hsac_params(params: Mapping[str, Any], additional_args: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """HierarchicalSAC hyperparameters from raw trial parameters.

    :param params: ``trial.params`` of a trial sampled by :func:`sample_hsac_params`.
    :param additional_args: ``goal_ranges`` turns ``goal_range_scale`` into ``goal_range``.
    :return: constructor keyword arguments.
    """
    out: dict[str, Any] = {}
    _convert_common(params, out)
    _convert_goal_range(params, additional_args, out)
    return out


def sample_hsac_params(
    trial: optuna.Trial, n_actions: int | None = None, n_envs: int = 1, additional_args: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """HierarchicalSAC: manager period c, manager and worker learning rates and batch sizes, worker entropy
    coefficient (fixed value or ``"auto"``), goal-range scale, intrinsic and manager reward scales, relabel
    threshold (HIRO's argmax or the seed's threshold), net sizes, gamma.

    :param trial: the Optuna trial.
    :param n_actions: the env's action size (unused; rl-zoo3's signature).
    :param n_envs: number of envs (unused; rl-zoo3's signature).
    :param additional_args: ``fixed`` and ``goal_ranges`` (see the module docstring).
    :return: constructor keyword arguments.
    """
    s = _Suggest(trial, additional_args)
    _common_offpolicy(s)
    _entropy(s)
    _hierarchy(s, _goal_ranges(additional_args))
    return convert_hsac_params(trial.params, additional_args)


def convert_hddpg_params(params: Mapping[str, Any], additional_args: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """HierarchicalDDPG hyperparameters from raw trial parameters (see :func:`convert_hsac_params`)."""
    return convert_hsac_params(params, additional_args)


def sample_hddpg_params(
    trial: optuna.Trial, n_actions: int | None = None, n_envs: int = 1, additional_args: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """HierarchicalDDPG: as HierarchicalSAC but the worker's Gaussian exploration noise instead of its entropy.

    :param trial: the Optuna trial.
    :param n_actions: unused (rl-zoo3's signature).
    :param n_envs: unused.
    :param additional_args: ``fixed`` and ``goal_ranges``.
    :return: constructor keyword arguments.
    """
    s = _Suggest(trial, additional_args)
    _common_offpolicy(s)
    s.float("action_noise_std", 0.02, 0.5, log=True)
    _hierarchy(s, _goal_ranges(additional_args))
    return convert_hddpg_params(trial.params, additional_args)


def convert_sac_params(params: Mapping[str, Any], additional_args: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """SB3 SAC hyperparameters from raw trial parameters."""
    out: dict[str, Any] = {}
    _convert_common(params, out)
    return out


def sample_sac_params(
    trial: optuna.Trial, n_actions: int | None = None, n_envs: int = 1, additional_args: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """SB3 SAC (the flat baseline): learning rate, batch size, gamma, tau, net sizes, entropy (fixed or auto).

    :param trial: the Optuna trial.
    :param n_actions: unused (rl-zoo3's signature).
    :param n_envs: unused.
    :param additional_args: ``fixed``.
    :return: constructor keyword arguments.
    """
    s = _Suggest(trial, additional_args)
    _common_offpolicy(s)
    s.float("tau", 0.001, 0.05, log=True)
    _entropy(s)
    return convert_sac_params(trial.params, additional_args)


def convert_ddpg_params(params: Mapping[str, Any], additional_args: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """SB3 DDPG hyperparameters from raw trial parameters (Gaussian noise: ``noise_type: normal``, ``noise_std``)."""
    out: dict[str, Any] = {}
    _convert_common(params, out)
    if "noise_std" in out:
        out["noise_type"] = "normal"
    return out


def sample_ddpg_params(
    trial: optuna.Trial, n_actions: int | None = None, n_envs: int = 1, additional_args: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """SB3 DDPG (the flat baseline): learning rate, batch size, gamma, tau, net sizes, Gaussian noise std.

    :param trial: the Optuna trial.
    :param n_actions: unused (rl-zoo3's signature).
    :param n_envs: unused.
    :param additional_args: ``fixed``.
    :return: hyperparameters in our config format (``noise_type``/``noise_std`` as rl-zoo3's yml keys).
    """
    s = _Suggest(trial, additional_args)
    _common_offpolicy(s)
    s.float("tau", 0.001, 0.05, log=True)
    s.float("noise_std", 0.02, 0.5, log=True)
    return convert_ddpg_params(trial.params, additional_args)


#: algorithm name -> its search space (the one table the tuner, rl-zoo3 and the docs read)
SEARCH_SPACES: dict[str, SearchSpace] = {
    "hsac": SearchSpace(
        sample_hsac_params,
        convert_hsac_params,
        (
            "manager_period (c) in {5, 10, 20}",
            "learning_rate (worker), manager_learning_rate: log-uniform 1e-5..3e-3",
            "batch_size in {64, 128, 256, 512}; manager_batch_size in {64, 128, 256}",
            "ent_coef (worker): 'auto' or fixed log-uniform 0.01..0.5",
            "goal_range: scale log-uniform 0.5..2 x the env's goal_spec ranges",
            "intrinsic_reward_scale: log-uniform 0.1..10; manager_reward_scale: log-uniform 0.01..1",
            "relabel_threshold: None (HIRO argmax) or uniform -10..2 (mean per-step log-likelihood)",
            "policy_kwargs net_arch in tiny [16,16], small [64,64], medium [256,256], big [400,300]",
            "gamma = 1 - log-uniform 1e-3..0.05",
        ),
    ),
    "hddpg": SearchSpace(
        sample_hddpg_params,
        convert_hddpg_params,
        ("as hsac, with action_noise_std (worker Gaussian noise) log-uniform 0.02..0.5 instead of ent_coef",),
    ),
    "sac": SearchSpace(
        sample_sac_params,
        convert_sac_params,
        (
            "learning_rate log-uniform 1e-5..3e-3; batch_size in {64, 128, 256, 512}; tau log-uniform 0.001..0.05",
            "ent_coef: 'auto' or fixed log-uniform 0.01..0.5; net_arch as hsac; gamma as hsac",
        ),
    ),
    "ddpg": SearchSpace(
        sample_ddpg_params,
        convert_ddpg_params,
        (
            "learning_rate log-uniform 1e-5..3e-3; batch_size in {64, 128, 256, 512}; tau log-uniform 0.001..0.05",
            "noise_std (normal noise) log-uniform 0.02..0.5; net_arch as hsac; gamma as hsac",
        ),
    ),
}


def search_space(algo: str) -> SearchSpace:
    """The search space of ``algo``.

    :param algo: a key of :data:`SEARCH_SPACES`.
    :raises ValueError: on an unknown name, listing the valid ones.
    """
    if algo not in SEARCH_SPACES:
        raise ValueError(f"--algo {algo!r}: no search space; valid: {', '.join(sorted(SEARCH_SPACES))}")
    return SEARCH_SPACES[algo]


#: algorithms registered with rl-zoo3 (its own ``sac``/``ddpg`` samplers are left as rl-zoo3 ships them)
ZOO_TUNED_ALGOS = ("hsac", "hddpg")


def nest_level_options(hyperparams: Mapping[str, Any]) -> dict[str, Any]:
    """``{"manager_kwargs.learning_rate": x}`` as ``{"manager_kwargs": {"learning_rate": x}}``, the constructor's form.

    rl-zoo3 passes sampled hyperparameters to the constructor as they are (over its config entry, a whole
    ``manager_kwargs`` replacing the entry's); ``sb3-hier tune`` merges the dotted form into the entry instead.

    :param hyperparams: hyperparameters, possibly with dotted level options.
    """
    out: dict[str, Any] = {}
    for key, value in hyperparams.items():
        group, dot, option = key.partition(".")
        if dot:
            out.setdefault(group, {})[option] = value
        else:
            out[key] = value
    return out


def _zoo_sampler(sample: SamplerFn) -> SamplerFn:
    def sampler(*args: Any, **kwargs: Any) -> dict[str, Any]:
        return nest_level_options(sample(*args, **kwargs))

    return sampler


def _zoo_converter(convert: ConverterFn) -> Callable[[dict[str, Any]], dict[str, Any]]:
    def converter(params: dict[str, Any]) -> dict[str, Any]:
        return nest_level_options(convert(params))

    return converter


def register_with_rl_zoo3() -> dict[str, SamplerFn]:
    """Put the samplers (and converters) of ``hsac``/``hddpg`` into rl-zoo3's ``HYPERPARAMS_SAMPLER`` and
    ``HYPERPARAMS_CONVERTER``, so ``python -m sb3_hier.zoo train --algo hsac ... --optimize`` searches our space
    (``--trial-id`` rebuilds a trial with the converter). rl-zoo3's own ``sac``/``ddpg`` entries stay as they are.
    Under rl-zoo3 the goal range is not searched (it does not pass the env; the goal range stays ``"auto"``).

    :return: the samplers registered, by algorithm name.
    """
    with require("zoo", feature="register_with_rl_zoo3"):
        import rl_zoo3.hyperparams_opt as hpo

    samplers = {name: _zoo_sampler(SEARCH_SPACES[name].sample) for name in ZOO_TUNED_ALGOS}
    hpo.HYPERPARAMS_SAMPLER.update(samplers)
    for name in ZOO_TUNED_ALGOS:
        hpo.HYPERPARAMS_CONVERTER[name] = _zoo_converter(SEARCH_SPACES[name].convert)  # type: ignore[assignment]
    # rl_zoo3.exp_manager imported the dicts by name: they are the same objects, so the update is seen there too.
    return samplers
