#!/usr/bin/env bash
# Skill reuse on Stack (zoo_configs/reuse/hsac.yml): stage 1 trains a goal-reaching worker on PandaLift-v0 with random
# hand and finger sub-goals (50k steps; its evaluations only checkpoint it); stage 2 trains a Stack manager with 100 demonstrations over that worker,
# kept as it is (60k steps), seed by seed; the flat baseline is SAC with the same demonstrations
# (zoo_configs/demos/sac.yml, manipulation_demos.sh). Every evaluation checkpoints model + buffers, so running the
# script again resumes. Then the curves, the run folders' data (the skills' in skill/) and the manager ablation of each
# Stack run in results/stack_reuse. Seed paper: 10M steps x 5 seeds.
# Usage: bash benchmarks/reproduce/stack_reuse.sh    (RUN_ROOT=... default runs/; SEEDS="0 1 2"; SKILL_STEPS, STEPS)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
SEEDS=${SEEDS:-0 1 2}
SKILL_STEPS=${SKILL_STEPS:-50000}
STEPS=${STEPS:-60000}
RUNS=$RUN_ROOT/reuse
OUT=results/stack_reuse
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
for seed in $SEEDS; do
  skill="$RUNS/hsac/sb3_hier-PandaLift-v0_$seed"
  sb3-hier train --algo hsac --env sb3_hier/PandaLift-v0 --seed "$seed" --config zoo_configs/reuse/hsac.yml \
    --out "$skill" --timesteps "$SKILL_STEPS" --eval-freq 10000 --eval-episodes 5 --checkpoint --resume --no-progress-bar --threads 1
  sb3-hier train --algo hsac --env sb3_hier/PandaStack-v0 --seed "$seed" --config zoo_configs/reuse/hsac.yml \
    --hparam "worker_from=$skill" --out "$RUNS/stack/hsac/sb3_hier-PandaStack-v0_$seed" --timesteps "$STEPS" \
    --eval-freq 10000 --eval-episodes 10 --checkpoint --resume --no-progress-bar --threads 1
done
sb3-hier plot "$RUNS/stack" --out "$OUT" --title "Panda Stack, 100 demonstrations, a worker reused from Lift, seeds $SEEDS"
bash benchmarks/reproduce/collect_runs.sh "$RUNS/stack" "$OUT" hsac
DEST_SUBDIR=skill bash benchmarks/reproduce/collect_runs.sh "$RUNS" "$OUT" hsac  # the stage-1 runs: the skills' data
for seed in $SEEDS; do
  sb3-hier evaluate "$RUNS/stack/hsac/sb3_hier-PandaStack-v0_$seed" --manager-ablation --episodes 50 \
    --out "$OUT/manager_ablation_seed$seed.csv"
done
