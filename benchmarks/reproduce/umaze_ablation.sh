#!/usr/bin/env bash
# Leave-one-out ablation of the library defaults on the deceptive point-mass U-maze (docs/benchmarks.md): each
# variant changes one default back to the seed paper's / HIRO's choice (or adds worker hindsight), 3 seeds x 20k
# steps, 64x64 networks, 10 deterministic episodes every 2.5k, learning_starts 1000, two runs at a time. Not in the
# list: replan_on_subgoal_reached and hide_goal_dims_from_worker, which the library no longer has (their logs in
# results/maze/umaze_ablation/runs are the measurements that decided it).
# Usage: bash benchmarks/reproduce/umaze_ablation.sh [SEED...]   (default 0 1 2; RUN_ROOT=... for the checkpoints)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
SEEDS=${*:-0 1 2}
# shellcheck disable=SC2086
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds $SEEDS --timesteps 20000 --net-arch 64 64 --jobs 2 \
  --out results/maze/umaze_ablation --checkpoint-dir "$RUN_ROOT/maze/umaze_ablation" --variants \
  hsac \
  'no-fast-manager=hsac:{"manager_kwargs": {"gradient_steps": -1}}' \
  'manager-lr-1e-4=hsac:{"manager_kwargs": {"learning_rate": 1e-4}}' \
  'alpha-lr-default=hsac:{"manager_kwargs": {"ent_coef_learning_rate": null}}' \
  'target-entropy-auto=hsac:{"manager_kwargs": {"target_entropy": "auto"}}' \
  'no-bootstrap=hsac:{"worker_kwargs": {"bootstraps_through_termination": false}}' \
  'goal-range-3=hsac:{"goal_range": 3.0}' \
  '+hindsight=hsac:{"worker_kwargs": {"hindsight_fraction": 0.5}}'
