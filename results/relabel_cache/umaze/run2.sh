#!/usr/bin/env bash
# more U-maze seeds: defaults vs relabel_max_age=1000 (seeds 3-5), and age 100 on seed 2 (the seed the 1000 cache lost)
. /work/main/.venv/bin/activate; cd /work/main
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 2 --timesteps 20000 --net-arch 64 64 --out /work/runs/cache_umaze \
  --variants 'hsac-cache100=hsac:{"relabel_max_age":100}' >> /work/runs/cache_umaze/log2 2>&1
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 3 4 5 --timesteps 20000 --net-arch 64 64 --out /work/runs/cache_umaze \
  --variants hsac 'hsac-cache1000=hsac:{"relabel_max_age":1000}' >> /work/runs/cache_umaze/log2 2>&1
