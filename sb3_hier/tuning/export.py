"""Exports of a study: best hyperparameters as a ``zoo_configs`` file, a trial table, Optuna's plots.

Files written into the output folder (all of them, plus ``summary.json``, by
:func:`sb3_hier.tuning.summary.export_study`; this module imports neither it nor :mod:`~sb3_hier.tuning.study`):

- ``best_<algo>.yml``: the base config entry of the env with the best trial's hyperparameters, in rl-zoo3's
  format (``sb3-hier train --config best_hsac.yml`` or ``python -m sb3_hier.zoo train -conf best_hsac.yml``).
- ``trials.csv`` / ``trials.md``: one row per trial (state, value, success, return, last reported step, duration,
  reason of a failure or pruning, hyperparameters).
- ``optimization_history.png``, ``param_importances.png``, ``intermediate_values.png`` (matplotlib, Agg backend).
"""

from __future__ import annotations

import csv
import json
import math
import warnings
from pathlib import Path
from typing import Any

from sb3_hier.common.extras import MissingExtraError, require
from sb3_hier.tuning.objective import FAILURE_ATTR, INTERRUPTED_ATTR, jsonable

with require("tune", feature=__name__):
    import optuna
    import yaml
    from optuna.trial import FrozenTrial, TrialState


def _yaml_value(key: str, value: Any) -> Any:
    """Config-file form of a hyperparameter: rl-zoo3 reads ``policy_kwargs`` etc. as Python expression strings."""
    if key in ("policy_kwargs", "replay_buffer_kwargs", "env_kwargs", "monitor_kwargs") and isinstance(value, dict):
        inner = ", ".join(f"{k}={v!r}" for k, v in value.items())
        return f"dict({inner})"
    return jsonable(value)


def best_config(study: optuna.Study, algo: str, env: str, config: str | Path | None = None) -> dict[str, Any]:
    """The env's entry of the base config with the best trial's hyperparameters applied.

    :param study: a study with at least one COMPLETE trial.
    :param algo: algorithm name.
    :param env: env id (the entry's key).
    :param config: base config file (default ``zoo_configs/<algo>.yml``).
    :raises ValueError: when the study has no completed trial.
    """
    from sb3_hier.experiments import config as cfg

    if not study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        raise ValueError(f"study {study.study_name!r}: no completed trial yet, so no best parameters")
    # a level's option ("manager_kwargs.learning_rate") goes into the entry's dict, as --hparam does it
    entry = cfg.merge_overrides(cfg.load_config(algo, env, config), study.best_trial.user_attrs.get("hyperparams") or {})
    return {key: _yaml_value(key, value) for key, value in entry.items()}


def write_best_config(study: optuna.Study, algo: str, env: str, path: str | Path, config: str | Path | None = None) -> Path:
    """Write :func:`best_config` as ``{env: entry}`` to ``path`` (a ready ``zoo_configs`` file).

    :param study: the study.
    :param algo: algorithm name.
    :param env: env id.
    :param path: output file.
    :param config: base config file.
    """
    entry = best_config(study, algo, env, config)
    best = study.best_trial
    header = (
        f"# Best {algo} hyperparameters for {env} from Optuna study {study.study_name!r}: trial {best.number}, value "
        f"{best.value:.4f} (success {best.user_attrs.get('success_rate')}, return {best.user_attrs.get('mean_return')}).\n"
        f"# Base entry: the config the study ran with; n_timesteps is the base config's, not the tuning budget.\n"
        f"# Use: sb3-hier train --algo {algo} --env {env} --config {Path(path).name}\n"
    )
    path = Path(path)
    path.write_text(header + yaml.safe_dump({env: entry}, sort_keys=False, default_flow_style=None))
    return path


def _reason(t: FrozenTrial) -> str:
    parts = []
    if FAILURE_ATTR in t.user_attrs:
        parts.append(str(t.user_attrs[FAILURE_ATTR]))
    elif t.user_attrs.get(INTERRUPTED_ATTR):
        parts.append("interrupted")
    elif t.state == TrialState.FAIL:
        parts.append("worker lost (heartbeat stale)")
    elif t.state == TrialState.PRUNED and t.intermediate_values:
        step = max(t.intermediate_values)
        parts.append(f"pruned at step {step}: value {t.intermediate_values[step]:.4f}")
    if "failed_trial" in t.system_attrs:
        parts.append(f"retry of trial {t.system_attrs['failed_trial']}")
    return "; ".join(parts)


def trial_rows(study: optuna.Study) -> list[dict[str, Any]]:
    """One dict per trial, for the tables."""
    rows = []
    for t in study.get_trials(deepcopy=False):
        duration = t.duration.total_seconds() if t.duration is not None else None
        last = max(t.intermediate_values) if t.intermediate_values else None
        rows.append(
            {
                "number": t.number,
                "state": t.state.name,
                "value": None if t.value is None or not math.isfinite(t.value) else round(t.value, 6),
                "success_rate": t.user_attrs.get("success_rate"),
                "mean_return": t.user_attrs.get("mean_return"),
                "last_step": last,
                "duration_s": None if duration is None else round(duration, 1),
                "reason": _reason(t),
                "params": json.dumps(jsonable(t.params), sort_keys=True),
            }
        )
    return rows


def write_tables(study: optuna.Study, out: str | Path) -> tuple[Path, Path]:
    """Write ``trials.csv`` and ``trials.md`` into ``out``."""
    out = Path(out)
    rows = trial_rows(study)
    cols = ["number", "state", "value", "success_rate", "mean_return", "last_step", "duration_s", "reason", "params"]
    csv_path = out / "trials.csv"
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    md = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        md.append("| " + " | ".join("" if r[c] is None else str(r[c]).replace("|", "\\|") for c in cols) + " |")
    md_path = out / "trials.md"
    md_path.write_text("\n".join(md) + "\n")
    return csv_path, md_path


def write_plots(study: optuna.Study, out: str | Path) -> dict[str, str]:
    """Optuna's optimization history, parameter importances and intermediate values as PNG files.

    A plot that cannot be made (e.g. importances need two completed trials with varying parameters, or matplotlib is
    not installed) is skipped; the reason is returned in place of the path (``"skipped: ..."``).
    """
    names = ("optimization_history", "param_importances", "intermediate_values")
    try:
        with require("plots", feature="the study plots"):
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
            from optuna.visualization import matplotlib as ovm
    except MissingExtraError as e:
        return {name: f"skipped: {e}" for name in names}

    out = Path(out)
    result: dict[str, str] = {}
    plots: dict[str, Any] = {
        "optimization_history": ovm.plot_optimization_history,
        "param_importances": ovm.plot_param_importances,
        "intermediate_values": ovm.plot_intermediate_values,
    }
    for name, fn in plots.items():
        path = out / f"{name}.png"
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ax = fn(study)
            fig = ax.figure if hasattr(ax, "figure") else ax.flat[0].figure
            fig.set_size_inches(8, 5)
            fig.tight_layout()
            fig.savefig(path, dpi=100)
            plt.close(fig)
            result[name] = str(path)
        except Exception as e:  # noqa: BLE001 - a missing plot must not lose the study's other exports
            result[name] = f"skipped: {type(e).__name__}: {e}"
            plt.close("all")
    return result
