#!/usr/bin/env bash
# run.sh SEED [WAIT_PID]: MediumDense, HSAC on HIRO's manager schedule, 300k steps, one seed, resumes from its checkpoint
[ -n "$2" ] && while kill -0 $2 2>/dev/null; do sleep 15; done
. /work/main/.venv/bin/activate; cd /work/main
OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointMaze_MediumDense-v3 --env-kwargs '{"continuing_task": true}' \
  --variants 'hsac-hiro=hsac:{"manager_gradient_steps": -1}' --seeds $1 --timesteps 300000 --eval-freq 5000 --eval-episodes 20 --net-arch 64 64 \
  --out /work/runs/md_hiro300 >> /work/runs/md_hiro300/seed$1.log 2>&1
