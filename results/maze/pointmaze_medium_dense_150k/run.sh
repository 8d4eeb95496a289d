#!/usr/bin/env bash
# run.sh VARIANT [WAIT_PID]: MediumDense, 3 seeds, 150k steps, one process, resumes from checkpoints
[ -n "$2" ] && while kill -0 $2 2>/dev/null; do sleep 15; done
. /work/main/.venv/bin/activate; cd /work/main
OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointMaze_MediumDense-v3 --env-kwargs '{"continuing_task": true}' \
  --variants $1 --seeds 0 1 2 --timesteps 150000 --eval-freq 5000 --eval-episodes 20 --net-arch 64 64 --out /work/runs/md150 >> /work/runs/md150/$1.log 2>&1
