"""Robustness curves of ``sb3-hier robustness``: sweeps to the breaking point and half-success magnitudes.

Works on the per-run rows of :mod:`sb3_hier.experiments.robustness`, which name their sweep ``dimension`` and the
``magnitude`` along it:

===========================  ======================================================  =======================================
dimension                    perturbation                                            magnitude
===========================  ======================================================  =======================================
``force-hand``               ``ForceDisturbance`` on the Panda hand                  force, N
``force-object``             ``ForceDisturbance`` on the task's object               force, N
``force-<body>``             ``ForceDisturbance`` on another MuJoCo body             force, N
``force-<body>|horizontal``  ``ForceDisturbance`` on that body, x-y directions only  force, N
``noise``                    ``SensorNoise`` on every observation entry              std
``friction``                 ``FrictionRandomization(scale_range=(low, high))``      ``max(1 - low, high - 1)``: the largest
                                                                                     deviation of the scale from nominal (for
                                                                                     the half-success: ``1 - low``, below)
``none``                     nothing (the 0 N column)                                0: the first point of every dimension
===========================  ======================================================  =======================================

**Sweeps** (:class:`Sweep`, :func:`run_sweep`): magnitudes ``0, step, 2 step, …`` up to a maximum, evaluated one
level at a time; with ``until_below`` the sweep stops at the first level where the best configuration (algorithm,
action mode, manager; the expert excluded) has a mean success over its runs below that fraction.

**Half-success magnitude** (:func:`half_success`, per run in :func:`half_success_runs`, per configuration in
:func:`summarize`): the magnitude at which success first falls to half its unperturbed value, linearly interpolated
between the two measured points around the crossing. A run that stays above half up to its largest measured
magnitude is *censored*: its value is that magnitude, a lower bound. A run without success unperturbed has none
(``undefined``). Friction's half-success is the reduction ``1 - low`` at which success halves, from the columns that
only lower friction (``high <= 1``): a scale below nominal and one above it change different things (slip, stick), so
one number along both would put × 0.02 beside × 2. Columns that raise friction stay in the tables and the figure.

``robustness_summary_runs.csv`` (:data:`HALF_RUN_COLUMNS`), one row per run, action mode, manager and dimension:

* ``env``, ``algo``, ``seed``, ``run``, ``mode``, ``manager``, ``dimension``, ``unit``;
* ``unperturbed_success``: its success in the 0 N column;
* ``half_magnitude``: the half-success magnitude (censored: the largest measured magnitude; undefined: empty);
* ``status``: ``reached``, ``censored`` (``> max measured``) or ``undefined`` (no success unperturbed);
* ``max_measured``: the largest magnitude measured in that dimension.

``robustness_summary.csv`` (:data:`SUMMARY_COLUMNS`), one row per env, algorithm, action mode, manager and dimension:

* ``env``, ``algo``, ``mode``, ``manager``, ``dimension``, ``unit``;
* ``n_seeds``: runs with a value (reached or censored); ``n_censored`` of them censored; ``n_undefined`` runs
  without success unperturbed (left out of the mean);
* ``half_mean``, ``half_ci95``: mean and 95 % Student-t CI half-width over those runs, censored runs at their lower
  bound; ``lower_bound`` is true when any run is censored (the mean is then a lower bound too);
* ``max_measured``: the largest magnitude measured; ``unperturbed_mean``: the mean unperturbed success.
"""

from __future__ import annotations

import functools
import math
import re
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sb3_hier.common.extras import MissingExtraError
from sb3_hier.envs.wrappers import PUSH_DIRECTIONS
from sb3_hier.experiments.common import mean_ci
from sb3_hier.experiments.evaluate import ACTION_MODES, MANAGERS, action_flags, write_rows

#: the scripted expert's ``algo`` (kept out of the sweeps' stopping rule)
EXPERT = "expert"
#: the unperturbed column's dimension, and that of a column combining perturbations (not on any curve)
NONE, COMBINED = "none", "combined"
#: manager settings, the first the default (the action modes are :data:`~sb3_hier.experiments.evaluate.ACTION_MODES`)
MANAGER_SETTINGS = MANAGERS

HALF_RUN_COLUMNS = ["env", "algo", "seed", "run", "mode", "manager", "dimension", "unit", "unperturbed_success",
                    "half_magnitude", "status", "max_measured"]  # fmt: skip
SUMMARY_COLUMNS = ["env", "algo", "mode", "manager", "dimension", "unit", "n_seeds", "n_censored", "n_undefined",
                   "half_mean", "half_ci95", "lower_bound", "max_measured", "unperturbed_mean"]  # fmt: skip

REACHED, CENSORED, UNDEFINED = "reached", "censored", "undefined"


# ---- names ------------------------------------------------------------------------------------------------------------


def force_dimension(body: str, directions: str = PUSH_DIRECTIONS[0]) -> str:
    """The dimension of a force sweep on ``body``: ``force-<body>``, with ``|horizontal`` for pushes in the x-y plane
    (``|`` is the one character a push body may not hold, so the body reads back whole)."""
    return f"force-{body}" if directions == PUSH_DIRECTIONS[0] else f"force-{body}|{directions}"


def parse_force_dimension(dimension: str) -> tuple[str, str]:
    """``(body, directions)`` of a :func:`force_dimension`."""
    body, _, directions = dimension.removeprefix("force-").partition("|")
    return body, directions or PUSH_DIRECTIONS[0]


def dimension_unit(dimension: str) -> str:
    """The unit of a dimension's half-success magnitude: ``N``, ``std`` or ``1 - scale`` (friction's reduction)."""
    if dimension.startswith("force-"):
        return "N"
    return {"noise": "std", "friction": "1 - scale"}.get(dimension, "")


def dimension_label(dimension: str) -> str:
    """What a dimension's axis reads, e.g. ``force on the hand (N)``."""
    if dimension.startswith("force-"):
        body, directions = parse_force_dimension(dimension)
        force = "force" if directions == PUSH_DIRECTIONS[0] else f"{directions} force"
        return f"{force} on the {body} (N)" if body in ("hand", "object") else f"{force} on body {body} (N)"
    return {"noise": "sensor-noise std", "friction": "friction reduction, 1 − scale"}.get(dimension, dimension)


def setting_label(algo: str, mode: str = ACTION_MODES[0], manager: str = MANAGER_SETTINGS[0]) -> str:
    """A row's name in tables and legends: ``hsac``, ``hsac (stochastic)``, ``hsac (stochastic worker)``,
    ``hsac (frozen manager)``, … (the defaults, deterministic actions and a re-planning manager, add nothing)."""
    extra = [mode.replace("-", " ")] if mode != ACTION_MODES[0] else []
    extra += [f"{manager} manager"] if manager != MANAGER_SETTINGS[0] else []
    return f"{algo} ({', '.join(extra)})" if extra else algo


def _setting(row: Mapping[str, Any]) -> tuple[str, str]:
    """``(mode, manager)`` of a row; rows of older CSVs, without them, are deterministic with a re-planning manager."""
    return str(row.get("mode") or ACTION_MODES[0]), str(row.get("manager") or MANAGER_SETTINGS[0])


def setting_order(algo: str, mode: str, manager: str) -> tuple[bool, str, int, int]:
    """Sort key of configurations: by algorithm (the expert last), then action mode and manager in their listed order."""
    mode_i = ACTION_MODES.index(mode) if mode in ACTION_MODES else len(ACTION_MODES)
    manager_i = MANAGER_SETTINGS.index(manager) if manager in MANAGER_SETTINGS else len(MANAGER_SETTINGS)
    return algo == EXPERT, algo, mode_i, manager_i


def _fmt(x: float) -> str:
    return f"{x:.4g}"


# ---- sweeps -----------------------------------------------------------------------------------------------------------


def check_fraction(until_below: float | None) -> float | None:
    """``until_below`` checked: None or a success fraction in the open interval (0, 1).

    :raises ValueError: naming ``--until-below`` otherwise.
    """
    if until_below is None:
        return None
    if isinstance(until_below, bool) or not isinstance(until_below, (int, float)) or not 0 < until_below < 1:
        raise ValueError(f"--until-below {until_below!r}: must be a success fraction in (0, 1), e.g. 0.5")
    return float(until_below)


@dataclass(frozen=True)
class Sweep:
    """Magnitudes ``step, 2 step, …`` up to ``maximum`` of one perturbation (after the unperturbed level 0).

    :param kind: ``"force"`` (N) or ``"noise"`` (std).
    :param step: the increment, > 0.
    :param maximum: the largest magnitude, >= ``step``.
    :raises ValueError: naming the argument (``--force-step``, ``--max-noise``, …) on a bad value.
    """

    kind: str
    step: float
    maximum: float

    def __post_init__(self) -> None:
        if self.kind not in ("force", "noise"):
            raise ValueError(f"kind={self.kind!r}: expected 'force' or 'noise'")
        unit = " (N)" if self.kind == "force" else " (std)"
        for flag, value in ((f"--{self.kind}-step", self.step), (f"--max-{self.kind}", self.maximum)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"{flag} {value!r}: must be a finite number > 0{unit}")
        if self.maximum < self.step:
            raise ValueError(
                f"--max-{self.kind} {self.maximum:g}: must be >= --{self.kind}-step {self.step:g} (the sweep's first level)"
            )
        object.__setattr__(self, "step", float(self.step))
        object.__setattr__(self, "maximum", float(self.maximum))

    def dimensions(self, push_bodies: Sequence[str], push_directions: Sequence[str] = PUSH_DIRECTIONS[:1]) -> list[str]:
        """The dimensions it sweeps: :func:`force_dimension` for each push body and direction set, or ``noise``."""
        if self.kind != "force":
            return ["noise"]
        return [force_dimension(b, d) for b in push_bodies for d in push_directions]

    def levels(self) -> list[float]:
        """``0, step, 2 step, …, <= maximum`` (rounded, so ``3 × 0.1`` is the ``0.3`` a cache key expects)."""
        n = int(math.floor(self.maximum / self.step + 1e-9))
        return [0.0] + [round(i * self.step, 10) for i in range(1, n + 1)]


def check_sweeps(
    until_below: float | None = None,
    force_step: float | None = None,
    max_force: float | None = None,
    noise_step: float | None = None,
    max_noise: float | None = None,
) -> tuple[float | None, list[Sweep]]:
    """The checked stopping fraction and sweeps of ``--until-below``, ``--force-step/--max-force`` and
    ``--noise-step/--max-noise``.

    :raises ValueError: on a fraction outside (0, 1), a step <= 0, a maximum below its step, a step without its
        maximum (or the reverse), or ``--until-below`` without a sweep.
    """
    fraction = check_fraction(until_below)
    sweeps = []
    for kind, step, maximum in (("force", force_step, max_force), ("noise", noise_step, max_noise)):
        if step is None and maximum is None:
            continue
        if step is None or maximum is None:
            given, missing = (f"--{kind}-step", f"--max-{kind}") if maximum is None else (f"--max-{kind}", f"--{kind}-step")
            raise ValueError(f"{given} needs {missing}: a sweep goes 0, STEP, 2 STEP, … up to the maximum")
        sweeps.append(Sweep(kind, step, maximum))
    if fraction is not None and not sweeps:
        raise ValueError(
            f"--until-below {fraction:g}: needs a sweep to stop, --force-step N --max-force N and/or --noise-step STD "
            "--max-noise STD"
        )
    return fraction, sweeps


def best_success(rows: Sequence[Mapping[str, Any]]) -> tuple[float, str] | None:
    """The best configuration's mean success over its runs (the expert left out), and its name.

    :param rows: per-run rows of one level (``algo``, ``success_rate``, optionally ``mode``/``manager``).
    :return: ``(mean success, setting label)``, or None without a run.
    """
    groups: dict[tuple[str, str, str], list[float]] = defaultdict(list)
    for r in rows:
        if r["algo"] != EXPERT:
            groups[(str(r["algo"]), *_setting(r))].append(float(r["success_rate"]))
    if not groups:
        return None
    # on a tie the first in table order wins: the default settings before the frozen manager or sampled actions
    key = max(sorted(groups, key=lambda k: setting_order(*k)), key=lambda k: sum(groups[k]) / len(groups[k]))
    return sum(groups[key]) / len(groups[key]), setting_label(*key)


@dataclass(frozen=True)
class SweepStop:
    """Where a sweep stopped and why.

    :param env: the env id.
    :param dimension: the swept dimension.
    :param level: the last level evaluated.
    :param best: the best mean success there and whose, or None (no runs).
    :param below: the sweep stopped because ``best`` fell below ``until_below`` (False: the maximum was reached).
    :param until_below: the stopping fraction, None for a plain grid.
    :param maximum: the sweep's maximum.
    """

    env: str
    dimension: str
    level: float
    best: tuple[float, str] | None
    below: bool
    until_below: float | None
    maximum: float

    def note(self) -> str:
        """One line for ``robustness.md``."""
        unit = dimension_unit(self.dimension)
        where = f"{self.env}, {dimension_label(self.dimension).split(' (')[0]}"
        best = "no runs" if self.best is None else f"best mean success {100 * self.best[0]:.1f} % ({self.best[1]})"
        fraction = f"{100 * (self.until_below or 0):.0f} %"
        if self.below and self.level == 0:
            return f"{where}: nothing swept, already below {fraction} unperturbed: {best}."
        if self.below:
            return f"{where}: stopped at {_fmt(self.level)} {unit}: {best} < {fraction}."
        if self.until_below is None:
            return f"{where}: swept 0–{_fmt(self.level)} {unit} (no --until-below); at {_fmt(self.level)} {unit}: {best}."
        return (
            f"{where}: reached the maximum {_fmt(self.maximum)} {unit} without falling below "
            f"{100 * self.until_below:.0f} %: {best} there."
        )


def run_sweep(
    env: str,
    dimension: str,
    levels: Sequence[float],
    evaluate_level: Callable[[float], list[dict[str, Any]]],
    until_below: float | None,
) -> tuple[list[dict[str, Any]], SweepStop]:
    """Evaluate ``levels`` in order until the best configuration's mean success is below ``until_below``.

    :param env: the env id (for the note).
    :param dimension: the swept dimension (for the note).
    :param levels: the magnitudes, the unperturbed 0 first (:meth:`Sweep.levels`).
    :param evaluate_level: the per-run rows (expert rows may be among them) of one magnitude.
    :param until_below: the stopping fraction; None evaluates every level.
    :return: all rows evaluated and where the sweep stopped.
    """
    rows: list[dict[str, Any]] = []
    best = None
    for level in levels:
        new = evaluate_level(level)
        rows += new
        best = best_success(new)
        if until_below is not None and best is not None and best[0] < until_below:
            return rows, SweepStop(env, dimension, level, best, True, until_below, levels[-1])
    return rows, SweepStop(env, dimension, levels[-1], best, False, until_below, levels[-1])


def sweep_all(
    envs: Sequence[str],
    sweeps: Sequence[Sweep],
    push_bodies: Sequence[str],
    evaluate_level: Callable[[str, str, float], list[dict[str, Any]]],
    until_below: float | None,
    verbose: bool = False,
    push_directions: Sequence[str] = PUSH_DIRECTIONS[:1],
) -> tuple[list[dict[str, Any]], list[SweepStop]]:
    """Every env's sweep along every dimension (:func:`run_sweep`), each stopping on its own.

    :param envs: env ids.
    :param sweeps: the sweeps (:func:`check_sweeps`).
    :param push_bodies: the force sweeps' bodies (``hand``, ``object``, names).
    :param evaluate_level: ``(env, dimension, magnitude) -> per-run rows`` of that env.
    :param until_below: the stopping fraction, or None.
    :param verbose: print where each sweep stopped.
    :param push_directions: the force sweeps' direction sets (``any``, ``horizontal``), each swept on every body.
    :return: all rows evaluated and the stops, in the order swept.
    """
    rows: list[dict[str, Any]] = []
    stops = []
    for env in envs:
        for sweep in sweeps:
            for dim in sweep.dimensions(push_bodies, push_directions):
                new, stop = run_sweep(env, dim, sweep.levels(), functools.partial(evaluate_level, env, dim), until_below)
                rows += new
                stops.append(stop)
                if verbose:
                    print(f"robustness: {stop.note()}", flush=True)
    return rows, stops


# ---- half-success magnitudes ------------------------------------------------------------------------------------------


def half_success(points: Sequence[tuple[float, float]], baseline: float) -> tuple[float, str]:
    """The magnitude at which success first falls to half of ``baseline``.

    :param points: ``(magnitude, success)`` measured along one dimension (any order; the baseline need not be among
        them).
    :param baseline: the unperturbed success (at magnitude 0).
    :return: ``(magnitude, "reached")``, linearly interpolated from the last point above half to the first at or below
        it; ``(largest measured magnitude, "censored")`` when success never falls to half; ``(nan, "undefined")``
        when the baseline is 0 (or NaN), since there is nothing to halve.
    """
    if not baseline > 0:  # also NaN
        return math.nan, UNDEFINED
    half = baseline / 2
    previous = (0.0, float(baseline))
    for m, s in sorted((float(m), float(s)) for m, s in points):
        if s <= half:
            m0, s0 = previous  # s0 > half >= s, so the slope is well defined
            return m0 + (s0 - half) * (m - m0) / (s0 - s), REACHED
        previous = (m, s)
    return max((float(m) for m, _ in points), default=0.0), CENSORED


def _lowers_friction(row: Mapping[str, Any]) -> bool:
    from sb3_hier.experiments.perturbations import Perturbation

    friction = Perturbation.from_row(row).friction
    return friction is not None and friction[1] <= 1.0


def half_success_runs(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per run, action mode, manager and swept dimension: the half-success magnitude (:data:`HALF_RUN_COLUMNS`).

    :param rows: per-run rows with ``dimension``, ``magnitude`` and ``success_rate``; each run's ``none`` row (the
        0 N column) is its baseline; runs without one get no row.
    """
    runs: dict[tuple[str, str, str, str, str, str], list[Mapping[str, Any]]] = defaultdict(list)
    for r in rows:
        runs[(str(r["env"]), str(r["algo"]), str(r.get("seed", "")), str(r["run"]), *_setting(r))].append(r)
    out = []
    for (env, algo, seed, run, mode, manager), rs in runs.items():
        baseline = next((float(r["success_rate"]) for r in rs if r["dimension"] == NONE), None)
        if baseline is None:
            continue
        dimensions = sorted({str(r["dimension"]) for r in rs} - {NONE, COMBINED})
        for dim in dimensions:
            points = [(float(r["magnitude"]), float(r["success_rate"])) for r in rs if r["dimension"] == dim
                      and (dim != "friction" or _lowers_friction(r))]  # fmt: skip
            if not points:  # friction only raised: no reduction to halve success along
                continue
            value, status = half_success(points, baseline)
            out.append({"env": env, "algo": algo, "seed": seed, "run": run, "mode": mode, "manager": manager,
                        "dimension": dim, "unit": dimension_unit(dim), "unperturbed_success": baseline,
                        "half_magnitude": value, "status": status,
                        "max_measured": max(m for m, _ in points)})  # fmt: skip
    return sorted(out, key=lambda r: (r["env"], *setting_order(r["algo"], r["mode"], r["manager"]), r["dimension"], r["seed"]))


def summarize(half_rows: Sequence[Mapping[str, Any]], confidence: float = 0.95) -> list[dict[str, Any]]:
    """Per env, algorithm, action mode, manager and dimension: mean ± CI of the half-success magnitude over seeds
    (:data:`SUMMARY_COLUMNS`; censored runs enter at their lower bound, undefined ones are left out and counted).

    :param half_rows: from :func:`half_success_runs`.
    :param confidence: CI level.
    """
    groups: dict[tuple[str, str, str, str, str], list[Mapping[str, Any]]] = defaultdict(list)
    for r in half_rows:
        groups[(str(r["env"]), str(r["algo"]), str(r["mode"]), str(r["manager"]), str(r["dimension"]))].append(r)
    out = []
    for (env, algo, mode, manager, dim), rs in groups.items():
        defined = [r for r in rs if r["status"] != UNDEFINED]
        n_censored = sum(r["status"] == CENSORED for r in defined)
        mean, ci = mean_ci([float(r["half_magnitude"]) for r in defined], confidence)
        out.append({"env": env, "algo": algo, "mode": mode, "manager": manager, "dimension": dim,
                    "unit": dimension_unit(dim), "n_seeds": len(defined), "n_censored": n_censored,
                    "n_undefined": len(rs) - len(defined), "half_mean": mean, "half_ci95": ci,
                    "lower_bound": n_censored > 0, "max_measured": max(float(r["max_measured"]) for r in rs),
                    "unperturbed_mean": mean_ci([float(r["unperturbed_success"]) for r in rs], confidence)[0]})  # fmt: skip
    return sorted(out, key=lambda r: (r["env"], *setting_order(r["algo"], r["mode"], r["manager"]), r["dimension"]))


def _summary_cell(s: Mapping[str, Any]) -> str:
    n, n_censored = int(s["n_seeds"]), int(s["n_censored"])
    if n == 0:
        return "– (no success unperturbed)"
    if n_censored == n:  # every run held above half: only the bound is known
        return f"> {_fmt(float(s['max_measured']))} ({n_censored}/{n} censored)"
    mean = f"{'≥ ' if n_censored else ''}{_fmt(float(s['half_mean']))}"
    text = f"{mean} (1 seed)" if n == 1 else f"{mean} ± {_fmt(float(s['half_ci95']))}"
    extra = [f"{n_censored}/{n} censored"] if n_censored else []
    extra += [f"{s['n_undefined']} without success unperturbed"] if int(s["n_undefined"]) else []
    return text + (f" ({', '.join(extra)})" if extra else "")


def summary_markdown(summary: Sequence[Mapping[str, Any]]) -> str:
    """The half-success magnitudes as Markdown, one table per env: a row per configuration, a column per dimension.

    :param summary: rows of :func:`summarize`.
    """
    parts = []
    for env in sorted({str(s["env"]) for s in summary}):
        rows = [s for s in summary if s["env"] == env]
        dims = sorted({str(s["dimension"]) for s in rows})
        settings = sorted({(str(s["algo"]), str(s["mode"]), str(s["manager"])) for s in rows}, key=lambda k: setting_order(*k))
        lines = [
            f"**{env}** — magnitude at which success falls to half its unperturbed value (mean ± 95 % CI over seeds; "
            "linear interpolation between measured points; `> X`: still above half at the largest magnitude X "
            "measured, `≥`: a mean with such censored seeds at their bound)",
            "",
            "| algorithm | " + " | ".join(dimension_label(d) for d in dims) + " |",
            "|---|" + "---:|" * len(dims),
        ]
        for algo, mode, manager in settings:
            cells = []
            for d in dims:
                s = next((s for s in rows if (s["algo"], s["mode"], s["manager"], s["dimension"]) == (algo, mode, manager, d)),
                         None)  # fmt: skip
                cells.append("–" if s is None else _summary_cell(s))
            lines.append(f"| {setting_label(algo, mode, manager)} | " + " | ".join(cells) + " |")
        parts.append("\n".join(lines))
    return "\n\n".join(parts) + "\n" if parts else ""


# ---- outputs -----------------------------------------------------------------------------------------------------------


def _file_part(dimension: str) -> str:
    """A dimension as part of a file name (a MuJoCo body name may hold anything)."""
    return re.sub(r"[^\w.-]", "_", dimension)


def write_curves(
    rows: Sequence[Mapping[str, Any]], agg: Sequence[Mapping[str, Any]], out: Path, stops: Sequence[SweepStop]
) -> tuple[dict[str, Any], list[Path], str, list[str]]:
    """The curve outputs of ``sb3-hier robustness`` in ``out``: ``robustness_summary_runs.csv``,
    ``robustness_summary.csv`` and ``robustness_<dimension>.png`` per swept dimension (none without matplotlib: a
    note says so).

    :param rows: per-run rows with ``dimension`` and ``magnitude``.
    :param agg: their aggregate (``robustness.csv``'s rows).
    :param out: the output folder (exists).
    :param stops: where the sweeps stopped.
    :return: ``{"summary_runs", "summary"}``, the files written, the Markdown sections (figures, sweeps,
        half-success table) and notes.
    """
    half_rows = half_success_runs(rows)
    summary = summarize(half_rows)
    files = [write_rows(list(half_rows), out / "robustness_summary_runs.csv", HALF_RUN_COLUMNS),
             write_rows(list(summary), out / "robustness_summary.csv", SUMMARY_COLUMNS)]  # fmt: skip
    figures: list[Path] = []
    notes = []
    dims = sorted({str(a["dimension"]) for a in agg} - {NONE, COMBINED})
    if dims:
        try:
            from sb3_hier.experiments.plot import plot_robustness

            figures = [plot_robustness(agg, out / f"robustness_{_file_part(d)}.png", [d]) for d in dims]
        except MissingExtraError as e:
            notes.append(f"no robustness_<dimension>.png figures: {e}")
    md = ""
    if figures:
        md += "\n## Robustness curves\n\n" + "\n".join(f"![{f.stem}]({f.name})" for f in figures) + "\n"
    if stops:
        md += "\n## Sweeps\n\n" + "\n".join(f"- {s.note()}" for s in stops) + "\n"
    if summary:
        md += "\n## Half-success magnitude\n\n" + summary_markdown(summary)
    return {"summary_runs": half_rows, "summary": summary}, files + figures, md, notes


__all__ = [
    "ACTION_MODES",
    "HALF_RUN_COLUMNS",
    "MANAGER_SETTINGS",
    "SUMMARY_COLUMNS",
    "Sweep",
    "SweepStop",
    "action_flags",
    "best_success",
    "check_fraction",
    "check_sweeps",
    "dimension_label",
    "force_dimension",
    "parse_force_dimension",
    "dimension_unit",
    "half_success",
    "half_success_runs",
    "run_sweep",
    "setting_label",
    "setting_order",
    "summarize",
    "summary_markdown",
    "sweep_all",
    "write_curves",
]
