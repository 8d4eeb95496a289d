#!/usr/bin/env bash
# The tuning figures of docs/tuning.md: two HierarchicalSAC studies run side by side (one process and one torch
# thread each, SQLite), each followed by retraining the best parameters and the Table 1 defaults on fresh seeds with
# the same budget, in the same invocation (--compare-seeds). Held fixed for speed in both: 64x64 networks.
# Usage: bash benchmarks/reproduce/tuning.sh    (RUN_ROOT=... for the studies' folders, default runs/)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
RUNS=$RUN_ROOT/tuning
export OMP_NUM_THREADS=1
python -m sb3_hier.tune --algo hsac --env sb3_hier/PointMassDense-v0 --trials 16 --timesteps 6000 \
  --hparam "policy_kwargs=dict(net_arch=[64, 64])" --hparam learning_starts=500 --n-evaluations 3 --eval-episodes 10 \
  --startup-trials 5 --out "$RUNS/hsac-pointmassdense" --compare-seeds 1 2 3 &
POINT=$!
python -m sb3_hier.tune --algo hsac --env sb3_hier/PandaReach-v0 --trials 10 --timesteps 3000 \
  --hparam "policy_kwargs=dict(net_arch=[64, 64])" --hparam learning_starts=500 --env-kwarg horizon=100 \
  --n-evaluations 2 --eval-episodes 10 --startup-trials 4 --out "$RUNS/hsac-pandareach" --compare-seeds 1 2 &
REACH=$!
wait "$POINT"
wait "$REACH"
# the committed part: tables, plots, summary, best config (not the trials' models)
for study in hsac-pointmassdense hsac-pandareach; do
  mkdir -p "results/tuning/$study"
  cp "$RUNS/$study"/{*.csv,*.md,*.png,*.yml,summary.json} "results/tuning/$study/"
done
