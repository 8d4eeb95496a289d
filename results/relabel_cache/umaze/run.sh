#!/usr/bin/env bash
. /work/main/.venv/bin/activate; cd /work/main
OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 0 1 2 --timesteps 20000 \
  --net-arch 64 64 --out /work/runs/cache_umaze --variants 'hsac-cache1000=hsac:{"relabel_max_age":1000}' >> /work/runs/cache_umaze/log 2>&1
