"""rl-zoo3 entry point with sb3_hier's algorithms: ``python -m sb3_hier.zoo <rl-zoo3 command> ...``.

``python -m sb3_hier.zoo train --algo hsac --env sb3_hier/PandaLift-v0 -conf zoo_configs/hsac.yml`` registers
``hsac``/``hddpg`` in ``rl_zoo3.utils.ALGOS`` and the ``sb3_hier/...`` env ids with gymnasium, then hands over to
``rl_zoo3.train.train()`` with the remaining arguments, unchanged. The other rl-zoo3 commands (``enjoy``,
``plot_train``, ``all_plots``, ``plot_from_file``) go through the same registration. Logs land in
rl-zoo3's layout (``-f logs``: ``logs/hsac/sb3_hier-PandaLift-v0_1/``), with ``is_success`` in the Monitor CSVs when
the config sets ``monitor_kwargs`` (ours do), so ``python -m rl_zoo3.plots.plot_train -a hsac -e
sb3_hier-PandaLift-v0 -f logs -y success`` plots success rates.

``-conf``/``--conf-file`` may be left out for ``hsac``/``hddpg``: ``train`` then reads the config sb3_hier ships for
the algorithm (``zoo_configs/<algo>.yml``, found as ``sb3-hier train`` finds it, see
:func:`sb3_hier.experiments.config.config_file`) instead of rl-zoo3's own ``hyperparams/<algo>.yml``, which has no
entry for them (:func:`with_default_config`). ``sac``/``ddpg`` stay rl-zoo3's algorithms with rl-zoo3's defaults.

Hyperparameter search samplers (``--optimize``) are registered through :func:`register` as well once the tuning
module provides them (``rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER``).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: our algorithm names for rl-zoo3 (its own sac/ddpg stay SB3's)
ZOO_ALGOS = ("hsac", "hddpg")


def register(samplers: dict[str, Callable[..., dict[str, Any]]] | None = None) -> None:
    """Make rl-zoo3 know sb3_hier: algorithms in ``rl_zoo3.utils.ALGOS``, env ids in gymnasium's registry, and the
    hsac/hddpg Optuna samplers (and converters) in rl-zoo3's ``HYPERPARAMS_SAMPLER`` so ``--optimize`` works.

    :param samplers: optional extra Optuna samplers per algorithm name, put into rl-zoo3's ``HYPERPARAMS_SAMPLER``.
    """
    import sb3_hier  # noqa: F401  (registers the env ids)
    from sb3_hier.common.extras import require
    from sb3_hier.experiments.config import ALGOS

    with require("zoo", feature="python -m sb3_hier.zoo"):
        import rl_zoo3
        import rl_zoo3.utils

    for name in ZOO_ALGOS:
        rl_zoo3.utils.ALGOS[name] = ALGOS[name]
        rl_zoo3.ALGOS[name] = ALGOS[name]
    from sb3_hier.tuning import register_with_rl_zoo3

    register_with_rl_zoo3()
    if samplers:
        with require("zoo", feature="python -m sb3_hier.zoo"):
            import rl_zoo3.hyperparams_opt

        rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER.update(samplers)


#: rl-zoo3 command -> (module, function, the extras it needs); each function reads ``sys.argv``
COMMANDS: dict[str, tuple[str, str, tuple[str, ...]]] = {
    "train": ("rl_zoo3.train", "train", ("zoo",)),
    "enjoy": ("rl_zoo3.enjoy", "enjoy", ("zoo",)),
    "plot_train": ("rl_zoo3.plots.plot_train", "plot_train", ("zoo", "plots")),
    "all_plots": ("rl_zoo3.plots.all_plots", "all_plots", ("zoo", "plots")),
    "plot_from_file": ("rl_zoo3.plots.plot_from_file", "plot_from_file", ("zoo", "plots")),
}


def _command(name: str) -> Callable[[], Any]:
    """The rl-zoo3 function of command ``name``, imported.

    :param name: a key of :data:`COMMANDS`.
    :raises MissingExtraError: when rl-zoo3 (or, for the plots, seaborn/pandas) is not installed.
    """
    from sb3_hier.common.extras import require

    module, function, extras = COMMANDS[name]
    with require(*extras, feature=f"python -m sb3_hier.zoo {name}"):
        return getattr(importlib.import_module(module), function)


class _ArgvError(Exception):
    """The command line cannot be read here; rl-zoo3's own parser reports it."""


class _Peek(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]  # never print or exit: rl-zoo3 reports it
        raise _ArgvError(message)


def _peek(args: list[str]) -> tuple[str | None, str | None, str | None]:
    """``(--algo, --env, -conf/--conf-file)`` as rl-zoo3's ``train`` parser reads ``args`` (the same option strings,
    ``--opt=value`` forms and unique prefixes such as ``--conf``); ``(None, None, None)`` when they cannot be read.
    """
    parser = _Peek(add_help=False)
    parser.add_argument("--algo", default=None)
    parser.add_argument("--env", default=None)
    parser.add_argument("-conf", "--conf-file", dest="conf_file", default=None)
    try:
        known, _ = parser.parse_known_args(args)
    except _ArgvError:
        return None, None, None
    return known.algo, known.env, known.conf_file


def with_default_config(args: list[str]) -> list[str]:
    """rl-zoo3 ``train`` arguments with ``-conf <shipped zoo_configs/<algo>.yml>`` in front when ``--algo`` is one of
    :data:`ZOO_ALGOS` (or sac/ddpg on an ``sb3_hier/`` env) and no ``-conf``/``--conf-file`` is given; other arguments
    are returned unchanged.

    The option goes first, so a config file given in any spelling rl-zoo3 accepts still wins (argparse keeps the last
    value of an option).

    :param args: rl-zoo3's ``train`` arguments (without the command name).
    :raises ConfigError: when sb3_hier's config of the algorithm cannot be found (a broken install).
    """
    algo, env, conf = _peek(args)
    has_conf = conf is not None
    # rl-zoo3's own sac/ddpg files know nothing of sb3_hier's envs: the shipped baselines' entries answer for those
    ours = algo in ZOO_ALGOS or (algo in ("sac", "ddpg") and str(env).startswith("sb3_hier/"))
    if not ours or has_conf:
        return list(args)
    from sb3_hier.experiments.config import config_file

    return ["-conf", str(config_file(str(algo))), *args]


def refuse_run_keys(args: list[str]) -> None:
    """Stop an rl-zoo3 ``train`` whose config entry sets keys only ``sb3-hier train`` reads (``demonstrations``):
    rl-zoo3 would hand them to the algorithm's constructor.

    :param args: rl-zoo3's ``train`` arguments (with ``-conf``).
    :raises ConfigError: naming the file, the entry and the keys.
    """
    import yaml

    from sb3_hier.experiments.config import RUN_KEYS, ConfigError

    _, env, conf = _peek(args)
    if env is None or conf is None or not conf.endswith((".yml", ".yaml")) or not Path(conf).is_file():
        return  # rl-zoo3 reports a missing file or a .py config itself
    entry = (yaml.safe_load(Path(conf).read_text()) or {}).get(env) or {}
    ours = sorted(RUN_KEYS & set(entry))
    if ours:
        raise ConfigError(
            f"{conf}: the {env} entry sets {ours}, which rl-zoo3 does not know; train it with "
            f"`sb3-hier train --algo <algo> --env {env} --config {conf}`"
        )


def main(argv: list[str] | None = None) -> int:
    """Register, then run the rl-zoo3 command ``argv[0]`` with ``argv[1:]`` as its command line.

    :param argv: e.g. ``["train", "--algo", "hsac", "--env", "sb3_hier/PointMass-v0", "-n", "500"]``.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in COMMANDS:
        given = repr(argv[0]) if argv else "nothing"
        print(f"python -m sb3_hier.zoo: got {given}; expected one of {', '.join(COMMANDS)} followed by rl-zoo3's arguments")
        return 2
    from sb3_hier.common.extras import MissingExtraError
    from sb3_hier.experiments.config import ConfigError

    try:
        register()
        run = _command(argv[0])
        args = with_default_config(argv[1:]) if argv[0] == "train" else argv[1:]
        if argv[0] == "train":
            refuse_run_keys(args)
    except (MissingExtraError, ConfigError) as e:
        print(f"python -m sb3_hier.zoo {argv[0]}: error: {e}", file=sys.stderr)
        return 2
    old = sys.argv
    sys.argv = [f"sb3_hier.zoo {argv[0]}", *args]
    try:
        run()
    finally:
        sys.argv = old
    return 0


if __name__ == "__main__":
    sys.exit(main())
