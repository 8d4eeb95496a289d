"""rl-zoo3 entry point with sb3_hier's algorithms: ``python -m sb3_hier.zoo <rl-zoo3 command> ...``.

``python -m sb3_hier.zoo train --algo hsac --env sb3_hier/PandaLift-v0 -conf zoo_configs/hsac.yml`` registers
``hsac``/``hddpg`` in ``rl_zoo3.utils.ALGOS`` and the ``sb3_hier/...`` env ids with gymnasium, then hands over to
``rl_zoo3.train.train()`` with the remaining arguments, unchanged. The other rl-zoo3 commands (``enjoy``,
``plot_train``, ``all_plots``, ``plot_from_file``) go through the same registration. Logs land in
rl-zoo3's layout (``-f logs``: ``logs/hsac/sb3_hier-PandaLift-v0_1/``), with ``is_success`` in the Monitor CSVs when
the config sets ``monitor_kwargs`` (ours do), so ``python -m rl_zoo3.plots.plot_train -a hsac -e
sb3_hier-PandaLift-v0 -f logs -y success`` plots success rates.

Hyperparameter search samplers (``--optimize``) are registered through :func:`register` as well once the tuning
module provides them (``rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER``).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

#: our algorithm names for rl-zoo3 (its own sac/ddpg stay SB3's)
ZOO_ALGOS = ("hsac", "hddpg")


def register(samplers: dict[str, Callable[..., dict[str, Any]]] | None = None) -> None:
    """Make rl-zoo3 know sb3_hier: algorithms in ``rl_zoo3.utils.ALGOS``, env ids in gymnasium's registry, and the
    hsac/hddpg Optuna samplers (and converters) in rl-zoo3's ``HYPERPARAMS_SAMPLER`` so ``--optimize`` works.

    :param samplers: optional extra Optuna samplers per algorithm name, put into rl-zoo3's ``HYPERPARAMS_SAMPLER``.
    """
    import rl_zoo3
    import rl_zoo3.utils

    import sb3_hier  # noqa: F401  (registers the env ids)
    from sb3_hier.experiments.config import ALGOS

    for name in ZOO_ALGOS:
        rl_zoo3.utils.ALGOS[name] = ALGOS[name]
        rl_zoo3.ALGOS[name] = ALGOS[name]
    from sb3_hier.tuning import register_with_rl_zoo3

    register_with_rl_zoo3()
    if samplers:
        import rl_zoo3.hyperparams_opt

        rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER.update(samplers)


def _commands() -> dict[str, Callable[[], Any]]:
    def train() -> Any:
        from rl_zoo3.train import train as f

        return f()

    def enjoy() -> Any:
        from rl_zoo3.enjoy import enjoy as f

        return f()

    def plot_train() -> Any:
        from rl_zoo3.plots.plot_train import plot_train as f

        return f()

    def all_plots() -> Any:
        from rl_zoo3.plots.all_plots import all_plots as f

        return f()

    def plot_from_file() -> Any:
        from rl_zoo3.plots.plot_from_file import plot_from_file as f

        return f()

    return {
        "train": train,
        "enjoy": enjoy,
        "plot_train": plot_train,
        "all_plots": all_plots,
        "plot_from_file": plot_from_file,
    }


def main(argv: list[str] | None = None) -> int:
    """Register, then run the rl-zoo3 command ``argv[0]`` with ``argv[1:]`` as its command line.

    :param argv: e.g. ``["train", "--algo", "hsac", "--env", "sb3_hier/PointMass-v0", "-n", "500"]``.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    commands = _commands()
    if not argv or argv[0] not in commands:
        given = repr(argv[0]) if argv else "nothing"
        print(f"python -m sb3_hier.zoo: got {given}; expected one of {', '.join(commands)} followed by rl-zoo3's arguments")
        return 2
    register()
    old = sys.argv
    sys.argv = [f"sb3_hier.zoo {argv[0]}", *argv[1:]]
    try:
        commands[argv[0]]()
    finally:
        sys.argv = old
    return 0


if __name__ == "__main__":
    sys.exit(main())
