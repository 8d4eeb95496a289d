"""Best-vs-defaults check after a study: retrain both on fresh seeds with the tuning budget, same evaluation.

The study's best value is the maximum over trials of a noisy measurement (selection bias), so it is not compared
with the defaults directly: the best hyperparameters and the base config (seed paper Table 1 defaults, plus the
``--hparam`` values the study held fixed) are both retrained on seeds the study did not use.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np


def compare_with_defaults(settings: Any, best_config: str | Path, seeds: Sequence[int]) -> list[dict[str, Any]]:
    """Train the base config and ``best_config`` for each seed; write ``comparison.csv``/``comparison.md``.

    :param settings: the study's :class:`~sb3_hier.tuning.study.TuneSettings`.
    :param best_config: the exported best-params file.
    :param seeds: training seeds (use ones the study did not train with).
    :return: one row per (variant, seed) plus a mean row per variant.
    """
    from sb3_hier.experiments.train import train

    out = Path(settings.out) / "compare"
    eval_freq = max(1, settings.timesteps // settings.n_evaluations)
    rows: list[dict[str, Any]] = []
    variants = {"defaults": (settings.config, dict(settings.fixed)), "best": (str(best_config), {})}
    for name, (config, hparams) in variants.items():
        for seed in seeds:
            res = train(
                settings.algo,
                settings.env,
                out / name / f"seed_{seed}",
                timesteps=settings.timesteps,
                seed=seed,
                config=config,
                hparams=hparams,
                env_kwargs=settings.env_kwargs,
                eval_freq=eval_freq,
                eval_episodes=settings.eval_episodes,
                checkpoint=False,
                resume=True,
                threads=1,
                command=f"sb3-hier tune (compare {name} seed {seed})",
            )
            final = res.final or {}
            rows.append(
                {
                    "variant": name,
                    "seed": seed,
                    "success_rate": final.get("success_rate"),
                    "mean_return": final.get("mean_return"),
                    "wall_seconds": final.get("wall_seconds"),
                }
            )
    for name in variants:
        mine = [r for r in rows if r["variant"] == name and r["seed"] != "mean"]
        rows.append(
            {
                "variant": name,
                "seed": "mean",
                "success_rate": float(np.mean([r["success_rate"] for r in mine])),
                "mean_return": float(np.mean([r["mean_return"] for r in mine])),
                "wall_seconds": float(np.mean([r["wall_seconds"] or 0.0 for r in mine])),
            }
        )
    cols = ["variant", "seed", "success_rate", "mean_return", "wall_seconds"]
    path = Path(settings.out)
    with open(path / "comparison.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    md = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        md.append("| " + " | ".join(f"{r[c]:.3f}" if isinstance(r[c], float) else str(r[c]) for c in cols) + " |")
    (path / "comparison.md").write_text("\n".join(md) + "\n")
    return rows
