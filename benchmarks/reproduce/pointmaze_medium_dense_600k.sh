#!/usr/bin/env bash
# Flat SAC on PointMaze_MediumDense (continuing task) to 600k steps, 3 seeds: seeds that have not settled at 90 %
# deterministic success by 300k (pointmaze_medium_dense_300k.sh) get the budget to. --keep-buffers keeps each
# finished run's replay buffer, so that a later call with a larger budget continues the run instead of starting it
# again (the buffer keeps the size of the first call's budget: 600k transitions here).
# Then the comparison with HSAC on HIRO's schedule (pointmaze_medium_dense_hiro_schedule.sh): summary_vs_hsac.* and
# curves_vs_hsac.png from both folders' evaluation logs.
# Usage: bash benchmarks/reproduce/pointmaze_medium_dense_600k.sh [SEED...]   (default seeds 0 1 2; RUN_ROOT=...)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
SEEDS=${*:-0 1 2}
OUT=results/maze/pointmaze_medium_dense_600k
CHECKPOINTS=$RUN_ROOT/maze/pointmaze_medium_dense_600k
MAZE=(python benchmarks/maze.py --env sb3_hier/PointMaze_MediumDense-v3 --env-kwargs '{"continuing_task": true}'
      --eval-freq 5000 --eval-episodes 20 --net-arch 64 64)
# hsac as measured: without the GoalEnv hindsight that is on by default since (HER on the manager's env goal,
# worker sub-goal hindsight); zoo_configs/her/ and goalenv_her.sh run the hierarchy with it
HIRO='hsac-hiro=hsac:{"manager_kwargs": {"gradient_steps": -1, "her_kwargs": null}, "worker_kwargs": {"hindsight_fraction": 0.0}}'
# shellcheck disable=SC2086
"${MAZE[@]}" --variants sac --seeds $SEEDS --timesteps 600000 --jobs 2 --keep-buffers --out "$OUT" \
  --checkpoint-dir "$CHECKPOINTS"
VS=$RUN_ROOT/maze/pointmaze_medium_dense_600k_vs_hsac
mkdir -p "$VS/runs"
cp "$OUT"/runs/sac_*.jsonl results/maze/pointmaze_medium_dense_hiro_schedule/runs/hsac-hiro_*.jsonl "$VS/runs/"
"${MAZE[@]}" --variants sac "$HIRO" --seeds 0 1 2 --timesteps 600000 --summarise-only --out "$VS"
cp "$VS/summary.json" "$OUT/summary_vs_hsac.json"
cp "$VS/summary.md" "$OUT/summary_vs_hsac.md"
cp "$VS/curves.png" "$OUT/curves_vs_hsac.png"
