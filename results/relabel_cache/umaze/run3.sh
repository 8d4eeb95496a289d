#!/usr/bin/env bash
# U-maze seeds 3-5: defaults vs relabel_max_age 100 and 1000 (after the seed-2 age-100 run ends)
while pgrep -f "hsac-cache100=hsac" >/dev/null; do sleep 20; done
. /work/main/.venv/bin/activate; cd /work/main
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 3 4 5 --timesteps 20000 --net-arch 64 64 --out /work/runs/cache_umaze \
  --variants hsac 'hsac-cache100=hsac:{"relabel_max_age":100}' 'hsac-cache1000=hsac:{"relabel_max_age":1000}' >> /work/runs/cache_umaze/log3 2>&1
