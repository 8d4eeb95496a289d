"""``sb3-hier robustness``: the seed's Table 2 — success % per algorithm and force level, mean and 95 % CI over seeds.

Each run is evaluated at every force level on the same seeded episodes; per-run results are cached in the run
folder (``robustness.json``, keyed by force, episodes, seed and action mode), so re-running only evaluates what is
missing. Outputs: ``robustness_runs.csv`` (one row per run and force), ``robustness.csv`` (aggregated) and
``robustness.md`` (the table).
"""

from __future__ import annotations

import json
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sb3_hier.experiments.common import find_runs, mean_ci, read_run
from sb3_hier.experiments.evaluate import evaluate, load_model, write_rows

CACHE_FILE = "robustness.json"
AGG_COLUMNS = ["env", "algo", "force", "n_seeds", "success_mean", "success_ci95", "return_mean", "return_ci95"]
RUN_COLUMNS = ["env", "algo", "seed", "run", "force", "success_rate", "mean_return", "mean_length", "episodes"]


def _key(force: float, episodes: int, seed: int, deterministic: bool) -> str:
    return f"force={float(force)}|episodes={episodes}|seed={seed}|deterministic={deterministic}"


def evaluate_runs(
    runs: Sequence[str | Path],
    forces: Sequence[float] = (0, 5, 10, 15),
    episodes: int = 10,
    seed: int = 10_000,
    deterministic: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    use_cache: bool = True,
    verbose: bool = False,
) -> list[dict[str, Any]]:
    """Per-run success at every force level (cached in each run folder).

    :param runs: run folders or sweep roots.
    :param forces: ForceDisturbance magnitudes (N).
    :param episodes: episodes per run and force.
    :param seed: seed of the first episode.
    :param deterministic: deterministic actions.
    :param env_kwargs: env kwargs merged over each run's.
    :param use_cache: reuse and extend ``robustness.json``.
    :param verbose: print progress.
    :return: rows with ``RUN_COLUMNS``.
    """
    rows: list[dict[str, Any]] = []
    for run_dir in find_runs(runs):
        meta = read_run(run_dir)
        cache_path = run_dir / CACHE_FILE
        cache: dict[str, Any] = json.loads(cache_path.read_text()) if use_cache and cache_path.is_file() else {}
        if env_kwargs:
            cache = {}
        missing = [f for f in forces if _key(f, episodes, seed, deterministic) not in cache]
        if missing:
            model, _ = load_model(run_dir)
            new = evaluate(run_dir, episodes=episodes, forces=missing, seed=seed, deterministic=deterministic,
                           env_kwargs=env_kwargs, model=model)  # fmt: skip
            for f, r in zip(missing, new):
                cache[_key(f, episodes, seed, deterministic)] = r
            if use_cache and not env_kwargs:
                cache_path.write_text(json.dumps(cache, indent=2))
        for f in forces:
            r = cache[_key(f, episodes, seed, deterministic)]
            rows.append({"env": meta["env"], "algo": meta["algo"], "seed": meta["seed"], "run": str(run_dir), **r})
            if verbose:
                print(f"{meta['algo']:>6} seed {meta['seed']} force {f:>5}: success {r['success_rate']:.2f}", flush=True)
    return rows


def aggregate(rows: Sequence[dict[str, Any]], confidence: float = 0.95) -> list[dict[str, Any]]:
    """Mean and CI half-width across seeds per (env, algorithm, force).

    :param rows: per-run rows from :func:`evaluate_runs`.
    :param confidence: CI level.
    """
    groups: dict[tuple[str, str, float], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(r["env"], r["algo"], float(r["force"]))].append(r)
    out = []
    for (env, algo, force), rs in sorted(groups.items()):
        s_mean, s_ci = mean_ci([r["success_rate"] for r in rs], confidence)
        r_mean, r_ci = mean_ci([r["mean_return"] for r in rs], confidence)
        out.append(
            {
                "env": env,
                "algo": algo,
                "force": force,
                "n_seeds": len(rs),
                "success_mean": s_mean,
                "success_ci95": s_ci,
                "return_mean": r_mean,
                "return_ci95": r_ci,
            }
        )
    return out


def markdown_table(agg: Sequence[dict[str, Any]]) -> str:
    """Table 2 as Markdown: one table per env, a row per algorithm, a column per force, cells ``mean ± CI`` in %."""
    parts = []
    for env in sorted({a["env"] for a in agg}):
        rows = [a for a in agg if a["env"] == env]
        forces = sorted({a["force"] for a in rows})
        algos = sorted({a["algo"] for a in rows})
        n = sorted({a["n_seeds"] for a in rows})
        lines = [
            f"**{env}** — success % (mean ± 95 % CI over {'/'.join(map(str, n))} seeds)",
            "",
            "| algorithm | " + " | ".join(f"{f:g} N" for f in forces) + " |",
            "|---|" + "---:|" * len(forces),
        ]
        for algo in algos:
            cells = []
            for f in forces:
                a = next((a for a in rows if a["algo"] == algo and a["force"] == f), None)
                if a is None:
                    cells.append("–")
                elif a["n_seeds"] < 2:  # one seed gives no interval: a "± 0.0" would claim a certainty there is not
                    cells.append(f"{100 * a['success_mean']:.1f} (1 seed)")
                else:
                    cells.append(f"{100 * a['success_mean']:.1f} ± {100 * a['success_ci95']:.1f}")
            lines.append(f"| {algo} | " + " | ".join(cells) + " |")
        parts.append("\n".join(lines))
    return "\n\n".join(parts) + "\n"


def robustness(
    runs: Sequence[str | Path],
    out: str | Path,
    forces: Sequence[float] = (0, 5, 10, 15),
    episodes: int = 10,
    seed: int = 10_000,
    deterministic: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    verbose: bool = False,
) -> dict[str, Any]:
    """Evaluate ``runs`` at every force, write ``robustness_runs.csv``, ``robustness.csv`` and ``robustness.md``.

    :param runs: run folders or sweep roots.
    :param out: output folder.
    :param forces: force magnitudes (N).
    :param episodes: episodes per run and force.
    :param seed: seed of the first episode.
    :param deterministic: deterministic actions.
    :param env_kwargs: env kwargs merged over each run's (e.g. a shorter horizon).
    :param verbose: print progress.
    :return: ``rows``, ``aggregate``, ``markdown`` and the written ``files``.
    """
    out = Path(out)
    rows = evaluate_runs(runs, forces, episodes, seed, deterministic, env_kwargs, verbose=verbose)
    agg = aggregate(rows)
    md = markdown_table(agg)
    out.mkdir(parents=True, exist_ok=True)
    files = [
        write_rows(rows, out / "robustness_runs.csv", RUN_COLUMNS),
        write_rows(agg, out / "robustness.csv", AGG_COLUMNS),
    ]
    (out / "robustness.md").write_text(md)
    files.append(out / "robustness.md")
    return {"rows": rows, "aggregate": agg, "markdown": md, "files": files}
