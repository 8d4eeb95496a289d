#!/usr/bin/env bash
# PointMaze_MediumDense (continuing task: the episode goes on past the goal, so the dense reward keeps paying for
# staying there), the library defaults against flat SAC, 64x64 networks, 3 seeds x 150k steps, 20 deterministic
# episodes every 5k. Each run checkpoints every evaluation and resumes when started again, so the runs can be split
# over processes (e.g. one call per variant, or per seed, on each core).
# Usage: bash benchmarks/reproduce/pointmaze_medium_dense_150k.sh [VARIANT [SEED...]]   (default: hsac and sac,
#        seeds 0 1 2; RUN_ROOT=... for the checkpoints, default runs/)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
# hsac as measured: without the GoalEnv hindsight that is on by default since (HER on the manager's env goal,
# worker sub-goal hindsight); zoo_configs/her/ and goalenv_her.sh run the hierarchy with it
HSAC='hsac=hsac:{"manager_kwargs": {"her_kwargs": null}, "worker_kwargs": {"hindsight_fraction": 0.0}}'
read -r -a WANTED <<< "${1:-hsac sac}"
[ $# -gt 0 ] && shift
SEEDS=${*:-0 1 2}
VARIANTS=()
for variant in "${WANTED[@]}"; do
  if [ "$variant" = hsac ]; then VARIANTS+=("$HSAC"); else VARIANTS+=("$variant"); fi
done
# shellcheck disable=SC2086
python benchmarks/maze.py --env sb3_hier/PointMaze_MediumDense-v3 --env-kwargs '{"continuing_task": true}' \
  --variants "${VARIANTS[@]}" --seeds $SEEDS --timesteps 150000 --eval-freq 5000 --eval-episodes 20 --net-arch 64 64 \
  --out results/maze/pointmaze_medium_dense_150k --checkpoint-dir "$RUN_ROOT/maze/pointmaze_medium_dense_150k"
