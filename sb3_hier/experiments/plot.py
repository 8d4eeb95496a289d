"""``sb3-hier plot``: learning curves (the seed's Figure 1) and the robustness chart, as PNG (+ the plotted CSV).

Learning curves come from each run's ``evaluations.csv``: success rate and return vs env steps, one line per
algorithm (per env), the mean across seeds with the 95 % CI shaded. Runs evaluated at different steps are
interpolated onto the union of their evaluation steps, each only within its own range.
"""

from __future__ import annotations

import csv
from collections import defaultdict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sb3_hier.common.extras import require
from sb3_hier.experiments.common import EVAL_FILE, find_runs, mean_ci, read_run
from sb3_hier.experiments.evaluate import write_rows
from sb3_hier.experiments.train import read_evaluations

CURVE_COLUMNS = [
    "env",
    "algo",
    "timesteps",
    "n_seeds",
    "success_mean",
    "success_ci95",
    "return_mean",
    "return_ci95",
    "stochastic_success_mean",
    "stochastic_success_ci95",
]
#: evaluations.csv column -> prefix of its curve columns (a column a run lacks gives NaN there)
_CURVE_KEYS = {"success_rate": "success", "mean_return": "return", "success_rate_stochastic": "stochastic_success"}


def learning_curves(runs: Sequence[str | Path]) -> list[dict[str, Any]]:
    """Mean and 95 % CI across seeds of success and return at each evaluation step, per (env, algorithm).

    :param runs: run folders or sweep roots.
    :return: rows with ``CURVE_COLUMNS``.
    :raises FileNotFoundError: when no run has evaluations.
    """
    groups: dict[tuple[str, str], list[list[dict[str, float]]]] = defaultdict(list)
    for run_dir in find_runs(runs, need_model=False):  # the curves need only the logs
        evals = read_evaluations(run_dir / EVAL_FILE)
        if evals:
            meta = read_run(run_dir)
            groups[(meta["env"], meta["algo"])].append(evals)
    if not groups:
        raise FileNotFoundError(f"no {EVAL_FILE} in the runs under {[str(r) for r in runs]}")
    rows = []
    for (env, algo), series in sorted(groups.items()):
        grid = np.unique(np.concatenate([[r["timesteps"] for r in s] for s in series]))
        per_run = {}
        for key in _CURVE_KEYS:
            mat = np.full((len(series), grid.size), np.nan)
            for i, s in enumerate(series):
                t = np.array([r["timesteps"] for r in s])
                y = np.array([r.get(key, np.nan) for r in s])
                inside = (grid >= t.min()) & (grid <= t.max())
                mat[i, inside] = np.interp(grid[inside], t, y)
            per_run[key] = mat
        for j, t in enumerate(grid):
            row: dict[str, Any] = {
                "env": env,
                "algo": algo,
                "timesteps": int(t),
                "n_seeds": int(np.isfinite(per_run["success_rate"][:, j]).sum()),
            }
            for key, prefix in _CURVE_KEYS.items():
                row[f"{prefix}_mean"], row[f"{prefix}_ci95"] = mean_ci(per_run[key][:, j])
            rows.append(row)
    return rows


STEPS_COLUMNS = ["env", "algo", "seed", "threshold", "timesteps", "wall_seconds", "final_timesteps", "final_success"]


def steps_to_success(runs: Sequence[str | Path], threshold: float = 0.9) -> list[dict[str, Any]]:
    """Per run: the first evaluation at which the deterministic success reached ``threshold``, its env steps and the
    run's wall-clock seconds until then (training and evaluation, as ``evaluations.csv`` records them).

    :param runs: run folders or sweep roots.
    :param threshold: success rate to reach.
    :return: rows with ``STEPS_COLUMNS``; ``timesteps`` and ``wall_seconds`` are ``None`` where it was never reached.
    """
    rows = []
    for run_dir in find_runs(runs, need_model=False):  # the curves need only the logs
        evals = read_evaluations(run_dir / EVAL_FILE)
        if not evals:
            continue
        meta = read_run(run_dir)
        hit = next((r for r in evals if r["success_rate"] >= threshold), None)
        rows.append(
            {
                "env": meta["env"],
                "algo": meta["algo"],
                "seed": meta["seed"],
                "threshold": threshold,
                "timesteps": None if hit is None else int(hit["timesteps"]),
                "wall_seconds": None if hit is None else hit["wall_seconds"],
                "final_timesteps": int(evals[-1]["timesteps"]),
                "final_success": evals[-1]["success_rate"],
            }
        )
    return rows


def _pyplot() -> Any:
    with require("plots", feature="sb3-hier plot"):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

    return plt


def plot_learning_curves(rows: Sequence[dict[str, Any]], path: str | Path, title: str | None = None) -> Path:
    """Success (left) and return (right) vs env steps, one row of panels per env, one line per algorithm.

    Solid lines are the deterministic policy (mean ± 95 % CI band); dashed lines, where the runs recorded it, the
    stochastic policy's success.

    :param rows: from :func:`learning_curves`.
    :param path: PNG file.
    :param title: figure title.
    """
    plt = _pyplot()
    envs = sorted({r["env"] for r in rows})
    fig, axes = plt.subplots(len(envs), 2, figsize=(11, 3.8 * len(envs)), squeeze=False)
    for i, env in enumerate(envs):
        for algo in sorted({r["algo"] for r in rows if r["env"] == env}):
            rs = [r for r in rows if r["env"] == env and r["algo"] == algo]
            t = np.array([r["timesteps"] for r in rs])
            n = max(r["n_seeds"] for r in rs)
            for ax, key, label in ((axes[i, 0], "success", "success rate"), (axes[i, 1], "return", "evaluation return")):
                m = np.array([r[f"{key}_mean"] for r in rs])
                ci = np.array([r[f"{key}_ci95"] for r in rs])
                (line,) = ax.plot(t, m, label=f"{algo} ({n} seed{'' if n == 1 else 's'})", linewidth=1.8)
                low, high = m - ci, m + ci
                if key == "success":  # a rate: the t-interval of a few seeds can overshoot [0, 1]
                    low, high = np.clip(low, 0.0, 1.0), np.clip(high, 0.0, 1.0)
                ax.fill_between(t, low, high, color=line.get_color(), alpha=0.2, linewidth=0)
                if key == "success" and np.isfinite([r["stochastic_success_mean"] for r in rs]).any():
                    # the stochastic policy (what training runs) beside the deterministic one users ship
                    ax.plot(t, [r["stochastic_success_mean"] for r in rs], linestyle="--", linewidth=1.2,
                            color=line.get_color(), label=f"{algo}, stochastic")  # fmt: skip
                ax.set_xlabel("env steps")
                ax.set_ylabel(label)
                ax.set_title(env, fontsize=10)
                ax.grid(alpha=0.3)
        axes[i, 0].set_ylim(-0.05, 1.05)
        axes[i, 0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def read_csv(path: str | Path) -> list[dict[str, Any]]:
    """Rows of a CSV with numeric fields converted to float."""
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            conv: dict[str, Any] = {}
            for k, v in row.items():
                try:
                    conv[k] = float(v)
                except (TypeError, ValueError):
                    conv[k] = v
            out.append(conv)
    return out


#: line style per (action mode, manager): the colour is the algorithm's, so one algorithm's settings read as a family
_SETTING_STYLES = {("deterministic", "replan"): "-", ("stochastic", "replan"): ":", ("deterministic", "frozen"): "-.",
                   ("stochastic", "frozen"): (0, (1, 1, 4, 1)), ("stochastic-worker", "replan"): (0, (5, 2)),
                   ("stochastic-worker", "frozen"): (0, (5, 2, 1, 2, 1, 2))}  # fmt: skip


def _robustness_curves(agg: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str], dict[tuple[str, str, str], list]]:
    """``(env, dimension) -> (algo, mode, manager) -> [(x, success %, CI %, n_seeds, span)]``: ``x`` is the
    magnitude (N, std), or on the friction axis the scale itself, the unperturbed column at 0 (friction: at 1) of every
    dimension of its env; ``span`` is ``(low, high)`` for a friction range drawn per episode (at ``x`` = its geometric
    mean), else None (rows of older CSVs: force on the hand, deterministic)."""
    from sb3_hier.experiments.robustness import Perturbation
    from sb3_hier.experiments.robustness_curves import COMBINED, NONE

    points: list[tuple[str, str, tuple[str, str, str], Perturbation, tuple[float, float, int]]] = []
    for r in agg:
        c = Perturbation.from_row(r)
        setting = (str(r["algo"]), str(r.get("mode") or "deterministic"), str(r.get("manager") or "replan"))
        seeds = int(float(r.get("n_seeds") or 1))  # hand-written or old tables may leave it out
        if c.dimension != COMBINED:
            points.append((str(r["env"]), c.dimension, setting, c, (100 * float(r["success_mean"]),
                                                                    100 * float(r["success_ci95"]), seeds)))  # fmt: skip
    dims = {(env, dim) for env, dim, *_ in points if dim != NONE}
    dims |= {(env, "force-hand") for env, *_ in points if not any(e == env for e, _ in dims)}  # only 0 N: one axis
    curves: dict[tuple[str, str], dict[tuple[str, str, str], list]] = defaultdict(lambda: defaultdict(list))
    for env, dim, setting, c, (m, ci, seeds) in points:
        for e, d in dims:
            if e == env and dim in (d, NONE):
                x, span = _axis_position(c, d)
                curves[(e, d)][setting].append((x, m, ci, seeds, span))
    return curves


def _axis_position(c: Any, dimension: str) -> tuple[float, tuple[float, float] | None]:
    """Where a column sits on a panel's x-axis. Friction is drawn against the scale on a log axis, because its
    deviation from 1 would put x 0.5 next to x 1.5 and x 0.02 next to x 2; a range sits at its geometric mean."""
    if dimension != "friction":
        return c.magnitude, None
    if c.friction is None:  # the unperturbed column
        return 1.0, None
    low, high = c.friction
    return (low, None) if low == high else (float(np.sqrt(low * high)), (low, high))


def plot_robustness(agg: Sequence[Mapping[str, Any]], path: str | Path, dimensions: Sequence[str] | None = None) -> Path:
    """Success % vs perturbation magnitude: a panel per env (row) and dimension (column: force on the hand, on the
    object, sensor noise, friction), a line per (algorithm, action mode, manager) — the mean over seeds with its 95 %
    CI band, the colour the algorithm's, the style the setting's — and the scripted expert dashed.

    :param agg: rows of ``robustness.csv`` (from :func:`sb3_hier.experiments.robustness.aggregate`; older files
        without ``body``/``mode``/``manager`` are read as force on the hand, deterministic, re-planning).
    :param path: PNG file.
    :param dimensions: the dimensions to draw (default: all in ``agg``), e.g. ``["force-object"]``.
    """
    from sb3_hier.experiments.robustness_curves import EXPERT, dimension_label, setting_label, setting_order

    plt = _pyplot()  # first: without the extra, say so before reading the rows
    curves = _robustness_curves(agg)
    panels = sorted(k for k in curves if dimensions is None or k[1] in dimensions)
    if not panels:
        raise ValueError(f"dimensions={list(dimensions or [])}: none in the rows; they have {sorted({d for _, d in curves})}")
    envs, dims = sorted({e for e, _ in panels}), sorted({d for _, d in panels})
    # one legend for the figure, outside the panels, so that no panel's curves hide behind it
    fig, axes = plt.subplots(len(envs), len(dims), figsize=(5 * len(dims) + 2.5, 3.8 * len(envs)), squeeze=False,
                             layout="constrained")  # fmt: skip
    legend: dict[str, Any] = {}
    colours = {a: f"C{i}" for i, a in enumerate(sorted({s[0] for c in curves.values() for s in c} - {EXPERT}))}
    seeds: dict[tuple[str, str, str], int] = defaultdict(int)  # per setting over all panels: one legend entry each
    for c in curves.values():
        for setting, pts in c.items():
            seeds[setting] = max(seeds[setting], *(p[3] for p in pts))
    for i, env in enumerate(envs):
        for j, dim in enumerate(dims):
            ax = axes[i, j]
            if (env, dim) not in curves:
                ax.set_axis_off()
                continue
            for setting, pts in sorted(curves[(env, dim)].items(), key=lambda kv: setting_order(*kv[0])):
                expert = setting[0] == EXPERT
                colour = "black" if expert else colours[setting[0]]
                ranges = [p for p in pts if p[4] is not None]
                if len(ranges) < len(pts):
                    x, m, ci = (np.array(v) for v in zip(*sorted(p[:3] for p in pts if p[4] is None)))
                    if expert:
                        (line,) = ax.plot(x, m, linestyle="--", color=colour, marker="x", linewidth=1.4)
                    else:
                        (line,) = ax.plot(x, m, linestyle=_SETTING_STYLES.get(setting[1:], "-"), color=colour,
                                          marker="o", markersize=3, linewidth=1.8)  # fmt: skip
                        # a rate: the t-interval of a few seeds can overshoot [0, 100]
                        ax.fill_between(x, np.clip(m - ci, 0, 100), np.clip(m + ci, 0, 100), color=colour, alpha=0.15,
                                        linewidth=0)  # fmt: skip
                    label = f"{setting_label(*setting)}, {seeds[setting]} seed{'' if seeds[setting] == 1 else 's'}, 95 % CI"
                    legend.setdefault(f"{EXPERT} (scripted)" if expert else label, line)
                for x_mid, m_r, ci_r, _, (low, high) in ranges:  # a scale drawn per episode: a bar over its range
                    ax.errorbar([x_mid], [m_r], xerr=[[x_mid - low], [high - x_mid]], yerr=None if expert else [[ci_r]],
                                color=colour, marker="x" if expert else "s", markersize=4, capsize=2, linewidth=1)  # fmt: skip
            if dim == "friction":
                ax.set_xscale("log")
                ax.xaxis.set_major_formatter(plt.FuncFormatter(lambda v, _: f"{v:g}"))  # 0.1, not 10^-1
            ax.set_xlabel("friction scale (× nominal; a bar: drawn per episode from that range)" if dim == "friction"
                          else dimension_label(dim))  # fmt: skip
            ax.set_ylabel("success %")
            ax.set_ylim(-5, 105)
            ax.set_title(env, fontsize=10)
            ax.grid(alpha=0.3)
    fig.legend(list(legend.values()), list(legend), loc="outside right upper", fontsize=8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot(
    runs: Sequence[str | Path] = (),
    out: str | Path = "results",
    robustness_csv: str | Path | None = None,
    title: str | None = None,
    threshold: float = 0.9,
) -> list[Path]:
    """Write ``learning_curves.png``, ``learning_curves.csv`` and ``steps_to_success.csv`` (steps and wall time to
    ``threshold`` deterministic success per run, :func:`steps_to_success`) when runs are given, and ``robustness.png``
    (success vs magnitude, a panel per env and perturbation dimension, :func:`plot_robustness`).

    :param runs: run folders or sweep roots.
    :param out: output folder.
    :param robustness_csv: a ``robustness.csv`` from ``sb3-hier robustness`` (optional).
    :param title: learning-curve figure title.
    :param threshold: the success rate ``steps_to_success.csv`` counts steps to, in (0, 1].
    :raises ValueError: when neither runs nor a robustness CSV are given, or a threshold outside (0, 1].
    """
    if not runs and robustness_csv is None:
        raise ValueError("plot: give run folders and/or --robustness robustness.csv")
    if not 0.0 < threshold <= 1.0:
        raise ValueError(f"threshold={threshold!r}: must be a success rate in (0, 1]")
    out = Path(out)
    files = []
    if runs:
        rows = learning_curves(runs)
        files.append(write_rows(rows, out / "learning_curves.csv", CURVE_COLUMNS))
        files.append(plot_learning_curves(rows, out / "learning_curves.png", title))
        files.append(write_rows(steps_to_success(runs, threshold), out / "steps_to_success.csv", STEPS_COLUMNS))
    if robustness_csv is not None:
        files.append(plot_robustness(read_csv(robustness_csv), out / "robustness.png"))
    return files
