#!/usr/bin/env bash
# DDPG and HDDPG on Panda Lift with their zoo_configs entries (DDPG's actor lr is 1e-4 there: at 1e-3 its actions
# saturate, see lift_ddpg_saturation.sh), 100k steps, 10 evaluation episodes every 5k, one torch thread. Each run
# checkpoints at every evaluation and resumes when started again, so a run can be stopped and continued; to end a
# run at an earlier checkpoint, run it again with STEPS=<that checkpoint's step> (it finalizes without training).
# The shareable part of each run folder then goes to results/lift/runs/<algo>_seed<k> (collect_runs.sh).
# GOMP_SPINCOUNT=20000 keeps torch's idle OpenMP thread from spinning on a core another run needs.
# Usage: bash benchmarks/reproduce/lift_ddpg_hddpg.sh ALGO [SEED...]    (ALGO: ddpg or hddpg; seeds default 0 1 2;
#        RUN_ROOT=... for the run folders, default runs/; STEPS=... for the budget)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
ALGO=$1; shift
SEEDS=${*:-0 1 2}
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
for seed in $SEEDS; do
  sb3-hier train --algo "$ALGO" --env sb3_hier/PandaLift-v0 --seed "$seed" --config "zoo_configs/$ALGO.yml" \
    --out "$RUN_ROOT/lift_ddpg_hddpg/$ALGO/sb3_hier-PandaLift-v0_$seed" --timesteps "${STEPS:-100000}" \
    --eval-freq 5000 --eval-episodes 10 --checkpoint --resume --threads 1 --no-progress-bar
done
bash benchmarks/reproduce/collect_runs.sh "$RUN_ROOT/lift_ddpg_hddpg" results/lift "$ALGO"
