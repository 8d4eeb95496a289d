"""Optuna hyperparameter search for sb3_hier's algorithms (``sb3-hier tune``, ``python -m sb3_hier.tune``).

- :mod:`~sb3_hier.tuning.spaces`: one sampler per algorithm in :data:`SEARCH_SPACES`; :func:`register_with_rl_zoo3`.
- :mod:`~sb3_hier.tuning.objective`: a trial = one :func:`~sb3_hier.experiments.train.train` run, pruned on its
  evaluations.
- :mod:`~sb3_hier.tuning.storage`: SQLite (default), PostgreSQL with heartbeat, journal file; the claim lock.
- :mod:`~sb3_hier.tuning.study`: :func:`tune` and its workers.
- :mod:`~sb3_hier.tuning.export`: best-params YAML, trial tables, plots.
"""

from sb3_hier.tuning.spaces import SEARCH_SPACES, register_with_rl_zoo3, search_space

__all__ = ["SEARCH_SPACES", "register_with_rl_zoo3", "search_space", "tune", "TuneSettings"]


def __getattr__(name: str):  # lazy: importing the package must not pull in torch/SB3
    if name in ("tune", "TuneSettings"):
        from sb3_hier.tuning import study

        return getattr(study, name)
    raise AttributeError(name)
