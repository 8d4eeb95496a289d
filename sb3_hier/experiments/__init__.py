"""Experiment tooling: ``sb3-hier train | evaluate | robustness | plot | plot-subgoals | sweep | package`` (see
docs/experiments.md).

Each verb is a module with a plain Python function (:func:`~sb3_hier.experiments.train.train`,
:func:`~sb3_hier.experiments.evaluate.evaluate`, :func:`~sb3_hier.experiments.robustness.robustness`,
:func:`~sb3_hier.experiments.plot.plot`, :func:`~sb3_hier.experiments.subgoals.plot_subgoals`,
:func:`~sb3_hier.experiments.sweep.sweep`,
:func:`~sb3_hier.experiments.package.package`); :mod:`sb3_hier.experiments.cli` only parses arguments.
"""

from sb3_hier.experiments.config import ALGOS, ConfigError

__all__ = ["ALGOS", "ConfigError"]
