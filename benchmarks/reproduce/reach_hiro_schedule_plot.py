"""Learning curves behind the zoo Reach entry's manager schedule: HSAC on HIRO's schedule against HSAC with one
manager step per env step and flat SAC (3 seeds each, 25k steps, 10 deterministic episodes per evaluation).
``sb3-hier plot`` labels curves by algorithm, and both HSAC sets are ``hsac``: they are relabeled here before plotting.
The inputs are run folders (with their models) as reach_hiro_schedule.sh and reach.sh leave them under RUN_ROOT::

    python benchmarks/reproduce/reach_hiro_schedule_plot.py --hiro runs/reach_hiro_schedule/hiro \
        --every-step runs/reach_hiro_schedule/every_step --sac runs/reach/sac --out results/reach_probes/hiro_schedule
"""

import argparse
from pathlib import Path

from sb3_hier.experiments.plot import CURVE_COLUMNS, learning_curves, plot_learning_curves, write_rows

TITLE = "Panda Reach (OSC_POSITION, horizon 50): manager schedules, 3 seeds each"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--hiro", type=Path, default=Path("runs/reach_hiro_schedule/hiro"))
    parser.add_argument("--every-step", type=Path, default=Path("runs/reach_hiro_schedule/every_step"))
    parser.add_argument("--sac", type=Path, default=Path("runs/reach/sac"), help="reach.sh's flat SAC runs")
    parser.add_argument("--out", type=Path, default=Path("results/reach_probes/hiro_schedule"))
    args = parser.parse_args()
    sets = {"hsac, HIRO's schedule": [args.hiro], "hsac, every env step": [args.every_step], "sac": [args.sac]}
    rows = [{**row, "algo": label} for label, runs in sets.items() for row in learning_curves(runs)]
    args.out.mkdir(parents=True, exist_ok=True)
    write_rows(rows, args.out / "learning_curves.csv", CURVE_COLUMNS)
    plot_learning_curves(rows, args.out / "learning_curves.png", TITLE)


if __name__ == "__main__":
    main()
