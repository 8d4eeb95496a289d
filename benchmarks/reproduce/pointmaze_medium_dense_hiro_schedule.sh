#!/usr/bin/env bash
# HSAC on PointMaze_MediumDense (continuing task) with HIRO's manager schedule (one manager gradient step per manager
# transition, manager_kwargs gradient_steps=-1), 3 seeds x 300k steps, 64x64 networks, 20 deterministic episodes
# every 5k; the schedule that learned MediumDense where the per-env-step default did not. Each run resumes from its
# checkpoint when started again.
# Usage: bash benchmarks/reproduce/pointmaze_medium_dense_hiro_schedule.sh [SEED...]   (default 0 1 2; RUN_ROOT=...)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
SEEDS=${*:-0 1 2}
# hsac as measured: without the GoalEnv hindsight that is on by default since (HER on the manager's env goal,
# worker sub-goal hindsight); zoo_configs/her/ and goalenv_her.sh run the hierarchy with it
HIRO='hsac-hiro=hsac:{"manager_kwargs": {"gradient_steps": -1, "her_kwargs": null}, "worker_kwargs": {"hindsight_fraction": 0.0}}'
# shellcheck disable=SC2086
python benchmarks/maze.py --env sb3_hier/PointMaze_MediumDense-v3 --env-kwargs '{"continuing_task": true}' \
  --variants "$HIRO" --seeds $SEEDS --timesteps 300000 \
  --eval-freq 5000 --eval-episodes 20 --net-arch 64 64 --jobs 2 \
  --out results/maze/pointmaze_medium_dense_hiro_schedule \
  --checkpoint-dir "$RUN_ROOT/maze/pointmaze_medium_dense_hiro_schedule"
