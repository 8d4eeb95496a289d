#!/usr/bin/env bash
# Sparse gymnasium-robotics PointMaze_Medium (reward 1 at the goal): the library defaults against flat SAC, 64x64
# networks, 3 seeds x 50k steps, 20 deterministic episodes every 5k, two runs at a time (--jobs 2).
# Evaluation logs, summary and curves go to results/maze/pointmaze_medium; checkpoints to RUN_ROOT (default runs/).
# Usage: bash benchmarks/reproduce/pointmaze_medium.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
# hsac as measured: without the GoalEnv hindsight that is on by default since (HER on the manager's env goal,
# worker sub-goal hindsight); zoo_configs/her/ and goalenv_her.sh run the hierarchy with it
HSAC='hsac=hsac:{"manager_kwargs": {"her_kwargs": null}, "worker_kwargs": {"hindsight_fraction": 0.0}}'
python benchmarks/maze.py --env sb3_hier/PointMaze_Medium-v3 --variants "$HSAC" sac --seeds 0 1 2 --timesteps 50000 \
  --eval-freq 5000 --eval-episodes 20 --net-arch 64 64 --jobs 2 \
  --out results/maze/pointmaze_medium --checkpoint-dir "$RUN_ROOT/maze/pointmaze_medium"
