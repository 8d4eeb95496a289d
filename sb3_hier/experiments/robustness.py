"""``sb3-hier robustness``: the seed's Table 2 — success % per algorithm and perturbation, mean and 95 % CI over seeds.

The columns of the table are the perturbations: one per force level (``ForceDisturbance``, N), then one per sensor-noise
std (``SensorNoise`` on every observation entry) and one per friction scale range (``FrictionRandomization``), the
last two at 0 N. Each run is evaluated in every column on the same seeded episodes; per-run results are cached in the
run folder (``robustness.json``, keyed by the perturbation, episodes, seed and action mode; a force-only column keeps
the key ``force=F|episodes=E|seed=S|deterministic=D``), so re-running only evaluates what is missing. With
``expert=True`` the scripted policy (:class:`~sb3_hier.envs.experts.ScriptedExpert`) adds an ``expert`` row,
evaluated on the env (and env kwargs) of the first run of each env, on the same episodes, in every column (it is not
cached: it is cheap and its script may change). Outputs: ``robustness_runs.csv`` (one row per run and column),
``robustness.csv`` (aggregated) and ``robustness.md`` (the table).
"""

from __future__ import annotations

import json
import math
import re
from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.experiments.common import find_runs, make_env, mean_ci, read_run
from sb3_hier.experiments.evaluate import evaluate, load_model, run_info, write_rows

CACHE_FILE = "robustness.json"
#: entry of ``robustness.json`` naming the model its cells were measured on
MODEL_KEY = "model"
#: the ``algo`` of the scripted expert's row
EXPERT = "expert"
AGG_COLUMNS = ["env", "algo", "perturbation", "force", "noise", "friction", "n_seeds",
               "success_mean", "success_ci95", "return_mean", "return_ci95"]  # fmt: skip
RUN_COLUMNS = ["env", "algo", "seed", "run", "perturbation", "force", "noise", "friction",
               "success_rate", "mean_return", "mean_length", "episodes"]  # fmt: skip


def parse_friction(value: str | Sequence[float]) -> tuple[float, float]:
    """A friction scale range from ``"LOW-HIGH"`` (``"0.5-1.5"``) or a pair.

    :param value: the text of ``--friction`` or a ``(low, high)`` pair.
    :return: ``(low, high)`` with ``0 < low <= high``.
    :raises ValueError: on a malformed or empty range.
    """
    text = value if isinstance(value, str) else "-".join(map(str, value))
    parts = re.split(r"(?<![eE])-", value.strip()) if isinstance(value, str) else list(value)
    try:
        low, high = (float(v) for v in parts)
    except (TypeError, ValueError):
        raise ValueError(f"--friction {text!r}: expected LOW-HIGH scale factors, e.g. 0.5-1.5") from None
    if not (math.isfinite(low) and math.isfinite(high) and 0 < low <= high):
        raise ValueError(f"--friction {text!r}: expected LOW-HIGH with 0 < LOW <= HIGH, e.g. 0.5-1.5")
    return low, high


@dataclass(frozen=True)
class Perturbation:
    """One column of Table 2: the perturbation wrappers an evaluation runs under.

    :param force: ``ForceDisturbance`` magnitude in N (0: none).
    :param noise: ``SensorNoise`` std on every observation entry (0: none).
    :param friction: ``FrictionRandomization`` scale range ``(low, high)``, or None.
    """

    force: float = 0.0
    noise: float = 0.0
    friction: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.force) and self.force >= 0):
            raise ValueError(f"--force {self.force}: must be a finite number >= 0 (N)")
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise ValueError(f"--noise {self.noise}: must be a finite std >= 0")
        object.__setattr__(self, "force", float(self.force))
        object.__setattr__(self, "noise", float(self.noise))
        if self.friction is not None:
            object.__setattr__(self, "friction", parse_friction(self.friction))

    @property
    def friction_text(self) -> str:
        """``"LOW-HIGH"`` as ``sb3-hier evaluate`` writes it, ``""`` without friction randomization."""
        return "" if self.friction is None else f"{self.friction[0]}-{self.friction[1]}"

    @property
    def label(self) -> str:
        """The column header: ``"5 N"``, ``"noise 0.01"``, ``"friction 0.5-1.5"`` (joined by ``+`` when combined)."""
        parts = [f"{self.force:g} N"] if self.force or (not self.noise and self.friction is None) else []
        if self.noise:
            parts.append(f"noise {self.noise:g}")
        if self.friction is not None:
            parts.append(f"friction {self.friction[0]:g}-{self.friction[1]:g}")
        return " + ".join(parts)

    @property
    def order(self) -> tuple[bool, bool, float, float, tuple[float, float]]:
        """Sort key of the columns: the forces first, then the noise levels, then the friction ranges."""
        extra = self.noise > 0 or self.friction is not None
        return extra, self.friction is not None, self.force, self.noise, self.friction or (0.0, 0.0)

    def key(self, episodes: int, seed: int, deterministic: bool) -> str:
        """The cache key in ``robustness.json`` (unchanged from the force-only format for a force-only column).

        :param episodes: episodes per evaluation.
        :param seed: seed of the first episode.
        :param deterministic: deterministic actions.
        """
        key = f"force={self.force}|episodes={episodes}|seed={seed}|deterministic={deterministic}"
        if self.noise:
            key += f"|noise={self.noise}"
        if self.friction is not None:
            key += f"|friction={self.friction_text}"
        return key

    def fields(self) -> dict[str, Any]:
        """The ``perturbation``, ``force``, ``noise`` and ``friction`` entries of a CSV row."""
        return {"perturbation": self.label, "force": self.force, "noise": self.noise, "friction": self.friction_text}

    @classmethod
    def from_row(cls, row: Mapping[str, Any]) -> Perturbation:
        """The column of a result row (rows of older CSVs without ``noise``/``friction`` are force-only).

        :param row: a row of ``robustness_runs.csv`` / ``robustness.csv`` or of :func:`evaluate_runs`.
        """
        friction = row.get("friction")
        noise = row.get("noise")
        return cls(
            float(row.get("force") or 0.0),
            float(noise) if noise not in (None, "") else 0.0,
            None if friction in (None, "") else parse_friction(friction),
        )


def columns(
    forces: Iterable[float] = (0, 5, 10, 15),
    noises: Iterable[float] = (),
    frictions: Iterable[str | Sequence[float]] = (),
) -> list[Perturbation]:
    """The table's columns: each force level, then each noise std and each friction range at 0 N (duplicates dropped).

    :param forces: ForceDisturbance magnitudes (N).
    :param noises: SensorNoise stds (``0`` is the unperturbed column).
    :param frictions: friction scale ranges, ``"LOW-HIGH"`` or ``(low, high)``.
    :raises ValueError: on a negative force or std, or a malformed friction range.
    """
    cells = [Perturbation(force=f) for f in forces]
    cells += [Perturbation(noise=s) for s in noises]
    cells += [Perturbation(friction=parse_friction(r)) for r in frictions]
    return list(dict.fromkeys(cells))


def evaluate_runs(
    runs: Sequence[str | Path],
    forces: Sequence[float] = (0, 5, 10, 15),
    episodes: int = 10,
    seed: int = 10_000,
    deterministic: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    use_cache: bool = True,
    verbose: bool = False,
    noises: Sequence[float] = (),
    frictions: Sequence[str | Sequence[float]] = (),
) -> list[dict[str, Any]]:
    """Per-run success in every column (cached in each run folder).

    :param runs: run folders or sweep roots.
    :param forces: ForceDisturbance magnitudes (N).
    :param episodes: episodes per run and column.
    :param seed: seed of the first episode.
    :param deterministic: deterministic actions.
    :param env_kwargs: env kwargs merged over each run's (the cache is then neither read nor written).
    :param use_cache: reuse and extend ``robustness.json``.
    :param verbose: print progress.
    :param noises: SensorNoise stds, one column each (at 0 N).
    :param frictions: FrictionRandomization scale ranges (``"0.5-1.5"`` or pairs), one column each (at 0 N).
    :return: rows with ``RUN_COLUMNS``.
    :raises ValueError: on a negative force or std, or a malformed friction range.
    """
    cells = columns(forces, noises, frictions)
    rows: list[dict[str, Any]] = []
    for run_dir in find_runs(runs):
        meta = read_run(run_dir)
        cache_path = run_dir / CACHE_FILE
        loaded: dict[str, Any] = json.loads(cache_path.read_text()) if use_cache and cache_path.is_file() else {}
        cache = {} if env_kwargs else dict(loaded)
        # The cells hold for one model: a run trained further since (a resumed or extended run) starts afresh. Caches
        # written before this field existed carry no step count and are kept.
        trained = meta.get("num_timesteps")
        if cache.get(MODEL_KEY, {}).get("num_timesteps", trained) != trained:
            cache = {}
        cache[MODEL_KEY] = {"num_timesteps": trained}
        missing = [c for c in cells if c.key(episodes, seed, deterministic) not in cache]
        if missing:
            model, _ = load_model(run_dir)
            by_wrappers: dict[tuple[float, tuple[float, float] | None], list[Perturbation]] = defaultdict(list)
            for c in missing:
                by_wrappers[(c.noise, c.friction)].append(c)
            for (noise, friction), group in by_wrappers.items():
                new = evaluate(run_dir, episodes=episodes, forces=[c.force for c in group], noise=noise, friction=friction,
                               seed=seed, deterministic=deterministic, env_kwargs=env_kwargs, model=model)  # fmt: skip
                for c, r in zip(group, new):
                    cache[c.key(episodes, seed, deterministic)] = r
        if use_cache and not env_kwargs and (missing or loaded.get(MODEL_KEY) != cache[MODEL_KEY]):
            cache_path.write_text(json.dumps(cache, indent=2))
        for c in cells:
            r = cache[c.key(episodes, seed, deterministic)]
            rows.append({"env": meta["env"], "algo": meta["algo"], "seed": meta["seed"], "run": str(run_dir), **r,
                         **c.fields()})  # fmt: skip
            if verbose:
                print(f"{meta['algo']:>6} seed {meta['seed']} {c.label:>16}: success {r['success_rate']:.2f}", flush=True)
    return rows


def evaluate_expert_rows(
    env_id: str,
    env_kwargs: dict[str, Any] | None,
    cells: Sequence[Perturbation],
    episodes: int = 10,
    seed: int = 10_000,
    verbose: bool = False,
) -> tuple[list[dict[str, Any]], str | None]:
    """The scripted expert's row: :class:`~sb3_hier.envs.experts.ScriptedExpert` in every column, on the episodes the
    runs see (:func:`~sb3_hier.common.evaluation.evaluate_success`: success at any step, ``seed + k`` for episode k).

    :param env_id: registered env id.
    :param env_kwargs: its constructor kwargs (those of the runs).
    :param cells: the columns.
    :param episodes: episodes per column.
    :param seed: seed of the first episode.
    :param verbose: print progress.
    :return: ``(rows, None)``, or ``([], reason)`` when the expert cannot drive this env (not a Panda env).
    """
    from sb3_hier.envs.experts import ScriptedExpert

    rows = []
    for c in cells:
        env = make_env(env_id, env_kwargs, force=c.force, noise=c.noise, friction=c.friction)
        try:
            try:
                expert = ScriptedExpert(env)
            except (TypeError, ValueError) as e:
                return [], f"no {EXPERT} row for {env_id}: {e}"
            res = evaluate_success(expert, env, episodes, seed=seed, deterministic=True)
        finally:
            env.close()
        rows.append({"env": env_id, "algo": EXPERT, "seed": "", "run": "ScriptedExpert", **res, **c.fields()})
        if verbose:
            print(f"{EXPERT:>6} {'':>6} {c.label:>16}: success {res['success_rate']:.2f}", flush=True)
    return rows, None


def aggregate(rows: Sequence[dict[str, Any]], confidence: float = 0.95) -> list[dict[str, Any]]:
    """Mean and CI half-width across seeds per (env, algorithm, column).

    :param rows: per-run rows from :func:`evaluate_runs` (and :func:`evaluate_expert_rows`).
    :param confidence: CI level.
    """
    groups: dict[tuple[str, str, Perturbation], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(r["env"], r["algo"], Perturbation.from_row(r))].append(r)
    out = []
    for (env, algo, cell), rs in sorted(groups.items(), key=lambda g: (g[0][0], g[0][1], g[0][2].order)):
        s_mean, s_ci = mean_ci([r["success_rate"] for r in rs], confidence)
        r_mean, r_ci = mean_ci([r["mean_return"] for r in rs], confidence)
        out.append(
            {
                "env": env,
                "algo": algo,
                **cell.fields(),
                "n_seeds": len(rs),
                "success_mean": s_mean,
                "success_ci95": s_ci,
                "return_mean": r_mean,
                "return_ci95": r_ci,
            }
        )
    return out


def markdown_table(agg: Sequence[dict[str, Any]], notes: Sequence[str] = ()) -> str:
    """Table 2 as Markdown: one table per env, a row per algorithm (the expert last), a column per perturbation, cells
    ``mean ± CI`` in % (one seed: no interval).

    :param agg: rows from :func:`aggregate` (force-only rows may lack ``noise``/``friction``).
    :param notes: lines added under the tables (e.g. why there is no expert row).
    """
    parts = []
    for env in sorted({a["env"] for a in agg}):
        rows = [a for a in agg if a["env"] == env]
        cells = sorted({Perturbation.from_row(a) for a in rows}, key=lambda c: c.order)
        algos = sorted({a["algo"] for a in rows}, key=lambda a: (a == EXPERT, a))
        n = sorted({a["n_seeds"] for a in rows if a["algo"] != EXPERT})
        over = f"over {'/'.join(map(str, n))} seed{'' if n == [1] else 's'}" if n else "one run"
        lines = [f"**{env}** — success % (mean ± 95 % CI {over})"]
        if any(c.noise or c.friction is not None for c in cells):
            lines += ["", "noise σ: SensorNoise std on every observation entry; friction a-b: FrictionRandomization "
                      "scale range; both at 0 N."]  # fmt: skip
        if EXPERT in algos:
            lines += ["", f"{EXPERT}: the scripted policy (ScriptedExpert), deterministic, one run of the same episodes "
                      "(an upper-bound reference, not a trained model)."]  # fmt: skip
        lines += [
            "",
            "| algorithm | " + " | ".join(c.label for c in cells) + " |",
            "|---|" + "---:|" * len(cells),
        ]
        for algo in algos:
            out = []
            for c in cells:
                a = next((a for a in rows if a["algo"] == algo and Perturbation.from_row(a) == c), None)
                if a is None:
                    out.append("–")
                elif a["n_seeds"] < 2:  # one seed gives no interval: a "± 0.0" would claim a certainty there is not
                    out.append(f"{100 * a['success_mean']:.1f} (1 seed)")
                else:
                    out.append(f"{100 * a['success_mean']:.1f} ± {100 * a['success_ci95']:.1f}")
            lines.append(f"| {algo} | " + " | ".join(out) + " |")
        parts.append("\n".join(lines))
    text = "\n\n".join(parts) + "\n"
    if notes:
        text += "\n" + "\n".join(f"Note: {n}" for n in notes) + "\n"
    return text


def robustness(
    runs: Sequence[str | Path],
    out: str | Path,
    forces: Sequence[float] = (0, 5, 10, 15),
    episodes: int = 10,
    seed: int = 10_000,
    deterministic: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    verbose: bool = False,
    noises: Sequence[float] = (),
    frictions: Sequence[str | Sequence[float]] = (),
    expert: bool = False,
) -> dict[str, Any]:
    """Evaluate ``runs`` in every column, write ``robustness_runs.csv``, ``robustness.csv`` and ``robustness.md``.

    :param runs: run folders or sweep roots.
    :param out: output folder.
    :param forces: force magnitudes (N), one column each.
    :param episodes: episodes per run and column.
    :param seed: seed of the first episode.
    :param deterministic: deterministic actions (the expert is deterministic either way).
    :param env_kwargs: env kwargs merged over each run's (e.g. a shorter horizon).
    :param verbose: print progress.
    :param noises: SensorNoise stds, one column each (at 0 N).
    :param frictions: FrictionRandomization scale ranges (``"0.5-1.5"`` or pairs), one column each (at 0 N).
    :param expert: add the scripted expert's row per env (skipped, with a printed note, where it cannot drive the
        env: a non-Panda env; OSC and ``JOINT_TORQUE`` controllers are both driven).
    :return: ``rows``, ``aggregate``, ``markdown``, ``notes`` and the written ``files``.
    :raises ValueError: on a negative force or std, or a malformed friction range.
    """
    out = Path(out)
    cells = columns(forces, noises, frictions)  # validates before any evaluation
    rows = evaluate_runs(runs, forces, episodes, seed, deterministic, env_kwargs, verbose=verbose, noises=noises,
                         frictions=frictions)  # fmt: skip
    notes: list[str] = []
    if expert:
        first: dict[str, dict[str, Any]] = {}
        for run_dir in find_runs(runs):
            info = run_info(run_dir)
            kwargs = {**info["env_kwargs"], **(env_kwargs or {})}
            if info["env"] not in first:
                first[info["env"]] = kwargs
            elif kwargs != first[info["env"]]:
                notes.append(f"{info['env']}: {run_dir} has env kwargs {kwargs}, the {EXPERT} row uses "
                             f"{first[info['env']]} (those of the first run)")  # fmt: skip
        for env_id, kwargs in first.items():
            new, reason = evaluate_expert_rows(env_id, kwargs, cells, episodes, seed, verbose=verbose)
            rows += new
            if reason is not None:
                notes.append(reason)
        if not deterministic:
            notes.append(f"runs act stochastically, the {EXPERT} row is deterministic")
        for n in notes:
            print(f"robustness: {n}", flush=True)
    agg = aggregate(rows)
    md = markdown_table(agg, notes)
    out.mkdir(parents=True, exist_ok=True)
    files = [
        write_rows(rows, out / "robustness_runs.csv", RUN_COLUMNS),
        write_rows(agg, out / "robustness.csv", AGG_COLUMNS),
    ]
    (out / "robustness.md").write_text(md)
    files.append(out / "robustness.md")
    return {"rows": rows, "aggregate": agg, "markdown": md, "notes": notes, "files": files}
