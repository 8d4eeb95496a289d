#!/usr/bin/env bash
# Is the hierarchy used? HierarchicalSAC (each task's zoo entry, seed 0) trained on the U-maze and on Panda Reach and
# Lift (OSC_POSITION), then the same worker evaluated with the manager's sub-goals, zeros, random goals and the first
# goal frozen (sb3-hier evaluate --manager-ablation, 50 deterministic and 50 stochastic episodes per mode).
# Usage: bash benchmarks/reproduce/manager_ablation.sh [TASK...]   (umaze reach lift; default umaze reach; RUN_ROOT=...)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
TASKS=${*:-umaze reach}
for task in $TASKS; do
  case $task in
    umaze) env=sb3_hier/PointUMaze-v0; steps=20000 ;;
    reach) env=sb3_hier/PandaReach-v0; steps=25000 ;;
    lift) env=sb3_hier/PandaLift-v0; steps=110000 ;;
    *) echo "unknown task $task (umaze, reach, lift)" >&2; exit 2 ;;
  esac
  run="$RUN_ROOT/manager_ablation/$task/hsac_seed0"
  sb3-hier train --algo hsac --env "$env" --seed 0 --timesteps "$steps" --out "$run" --eval-freq 2500 --eval-episodes 10
  mkdir -p "results/manager_ablation/$task"
  sb3-hier evaluate "$run" --manager-ablation --episodes 50 --out "results/manager_ablation/$task/deterministic.csv"
  sb3-hier evaluate "$run" --manager-ablation --episodes 50 --stochastic --out "results/manager_ablation/$task/stochastic.csv"
  cp "$run/evaluations.csv" "results/manager_ablation/$task/evaluations.csv"
done
