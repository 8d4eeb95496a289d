#!/usr/bin/env bash
# Copy the shareable part of each run folder of a sweep (model, config, command, evaluations, robustness cache, run.json
# with the commit) into results/<name>/runs/<algo>_seed<k>, as committed next to the tables.
# Usage: bash results/collect_runs.sh RUNS_DIR RESULTS_DIR [ALGO...]
set -euo pipefail
RUNS=$1; OUT=$2; shift 2
ALGOS=${*:-$(ls "$RUNS")}
for algo in $ALGOS; do
  for run in "$RUNS/$algo"/*_[0-9]*; do
    seed=${run##*_}
    dest="$OUT/runs/${algo}_seed${seed}"
    rm -rf "$dest" && mkdir -p "$dest"
    for f in 0.monitor.csv command.txt config.yml evaluations.csv model.zip robustness.json run.json; do
      [ -f "$run/$f" ] && cp "$run/$f" "$dest/"
    done
  done
done
git rev-parse HEAD > "$OUT/commit.txt"
