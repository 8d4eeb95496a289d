#!/usr/bin/env bash
# Copy the shareable part of each run folder of a sweep (config, command, monitor and evaluation CSVs, robustness
# cache, run.json with the commit) into RESULTS_DIR/runs/<algo>_seed<k>, and the commit into RESULTS_DIR/commit.txt.
# Model zips and replay buffers stay in the run folders: the scripts here reproduce them, results/ holds data only.
# Usage: bash benchmarks/reproduce/collect_runs.sh RUNS_DIR RESULTS_DIR [ALGO...]
#   RUNS_DIR holds <algo>/<env>_<seed>/ (the layout of `sb3-hier sweep`); DEST_SUBDIR=... replaces "runs"
set -euo pipefail
RUNS=$1; OUT=$2; shift 2
DEST_SUBDIR=${DEST_SUBDIR:-runs}
ALGOS=${*:-$(ls "$RUNS")}
for algo in $ALGOS; do
  for run in "$RUNS/$algo"/*_[0-9]*; do
    [ -d "$run" ] || continue  # no runs of this algorithm (the pattern did not match)
    seed=${run##*_}
    dest="$OUT/$DEST_SUBDIR/${algo}_seed${seed}"
    rm -rf "$dest" && mkdir -p "$dest"
    for f in 0.monitor.csv command.txt config.yml evaluations.csv robustness.json run.json; do
      if [ -f "$run/$f" ]; then cp "$run/$f" "$dest/"; fi
    done
  done
done
mkdir -p "$OUT"
git rev-parse HEAD > "$OUT/commit.txt"
