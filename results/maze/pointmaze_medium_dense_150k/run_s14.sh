#!/usr/bin/env bash
# run_s14.sh VARIANT SEEDS... : MediumDense 150k, resumes from checkpoints (session 14 split of run.sh across two processes)
V=$1; shift
. /work/main/.venv/bin/activate; cd /work/main
OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointMaze_MediumDense-v3 --env-kwargs '{"continuing_task": true}' \
  --variants $V --seeds "$@" --timesteps 150000 --eval-freq 5000 --eval-episodes 20 --net-arch 64 64 --out /work/runs/md150 >> /work/runs/md150/$V.log 2>&1
