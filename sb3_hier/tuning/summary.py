"""What a study has done: its trials counted by state, and :func:`export_study`, which writes every export.

The bookkeeping that both the workers (:mod:`~sb3_hier.tuning.study`, deciding whether to start a trial) and the
exports need lives here, so that neither of those two modules imports the other: :mod:`~sb3_hier.tuning.study`
runs a study and calls :func:`export_study`; :mod:`~sb3_hier.tuning.export` writes the individual files
(best-params YAML, trial tables, plots) and knows nothing of the workers. ``summary.json`` is written here.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

from sb3_hier.common.extras import require
from sb3_hier.tuning.export import write_best_config, write_plots, write_tables
from sb3_hier.tuning.objective import FAILURE_ATTR, jsonable

with require("tune", feature=__name__):
    import optuna
    from optuna.trial import FrozenTrial, TrialState


def counts(trial: FrozenTrial) -> bool:
    """True when ``trial`` counts towards ``--trials``: COMPLETE, PRUNED, or FAIL with a recorded reason."""
    if trial.state in (TrialState.COMPLETE, TrialState.PRUNED):
        return True
    return trial.state == TrialState.FAIL and FAILURE_ATTR in trial.user_attrs


def trial_counts(study: optuna.Study) -> dict[str, int]:
    """Trials by state (``done`` = those that count towards ``--trials``)."""
    trials = study.get_trials(deepcopy=False)
    out = {s.name.lower(): 0 for s in TrialState}
    for t in trials:
        out[t.state.name.lower()] += 1
    out["done"] = sum(counts(t) for t in trials)
    out["diverged"] = sum(1 for t in trials if t.state == TrialState.FAIL and FAILURE_ATTR in t.user_attrs)
    out["total"] = len(trials)
    return out


def settings_dict(s: Any) -> dict[str, Any]:
    """``s`` (a :class:`~sb3_hier.tuning.study.TuneSettings`, or any dataclass) as a plain dict (for the summary)."""
    return dataclasses.asdict(s)


def export_study(
    study: optuna.Study, settings: Any, wall_seconds: float | None = None
) -> tuple[dict[str, str], dict[str, Any] | None]:
    """Write all exports of ``study`` into ``settings.out``; return ``(files, best)``.

    Files: ``best_<algo>.yml`` (when a trial completed), ``trials.csv``/``trials.md``, the plots (see
    :mod:`~sb3_hier.tuning.export`) and ``summary.json`` (counts by state, wall time, best trial, storage, settings
    and the ``optuna-dashboard`` command).

    :param study: the study.
    :param settings: its :class:`~sb3_hier.tuning.study.TuneSettings` (read: ``out``, ``algo``, ``env``, ``config``,
        ``spec``; the whole dataclass goes into the summary).
    :param wall_seconds: wall time of this invocation (recorded in the summary).
    """
    out = Path(settings.out)
    out.mkdir(parents=True, exist_ok=True)
    files: dict[str, str] = {}
    best: dict[str, Any] | None = None
    if study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        path = write_best_config(study, settings.algo, settings.env, out / f"best_{settings.algo}.yml", settings.config)
        files["best_config"] = str(path)
        bt = study.best_trial
        best = {
            "number": bt.number,
            "value": bt.value,
            "success_rate": bt.user_attrs.get("success_rate"),
            "mean_return": bt.user_attrs.get("mean_return"),
            "params": jsonable(bt.params),
            "hyperparams": bt.user_attrs.get("hyperparams"),
        }
    csv_path, md_path = write_tables(study, out)
    files["trials_csv"], files["trials_md"] = str(csv_path), str(md_path)
    files.update(write_plots(study, out))
    spec = settings.spec
    summary = {
        "study_name": study.study_name,
        "storage": spec.display,
        "dashboard": f"optuna-dashboard {spec.display}",
        "counts": trial_counts(study),
        "wall_seconds_this_run": None if wall_seconds is None else round(wall_seconds, 1),
        "best": best,
        "settings": jsonable(settings_dict(settings)),
        "files": files,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    files["summary"] = str(out / "summary.json")
    return files, best
