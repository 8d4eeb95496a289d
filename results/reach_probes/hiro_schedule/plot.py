"""Learning curves behind the zoo Reach entry's manager schedule: HSAC on HIRO's schedule (this folder) against the
per-env-step HSAC and flat SAC of results/reach (3 seeds each, 25k steps, 10 deterministic episodes per evaluation).
``sb3-hier plot`` labels curves by algorithm, so the two HSAC sets are relabeled here before plotting.

    python results/reach_probes/hiro_schedule/plot.py
"""

from pathlib import Path

from sb3_hier.experiments.plot import CURVE_COLUMNS, learning_curves, plot_learning_curves, write_rows

HERE = Path(__file__).resolve().parent
REACH = HERE.parents[1] / "reach" / "runs"
SETS = {
    "hsac, HIRO's schedule": [HERE / f"hsac_seed{s}" for s in range(3)],
    "hsac, every env step": [REACH / f"hsac_seed{s}" for s in range(3)],
    "sac": [REACH / f"sac_seed{s}" for s in range(3)],
}
rows = [{**row, "algo": label} for label, runs in SETS.items() for row in learning_curves(runs)]
write_rows(rows, HERE / "learning_curves.csv", CURVE_COLUMNS)
TITLE = "Panda Reach (OSC_POSITION, horizon 50): manager schedules, 3 seeds each"
plot_learning_curves(rows, HERE / "learning_curves.png", TITLE)
