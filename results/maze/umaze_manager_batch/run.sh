#!/usr/bin/env bash
# U-maze, manager batch 16 and 32 against the defaults' 128 (throughput lever of issue 11), 3 seeds x 20k, §2a protocol
while pgrep -f "run_s14.sh hsac 1" >/dev/null; do sleep 20; done
. /work/main/.venv/bin/activate; cd /work/main; (date; git rev-parse HEAD; git status --short) > /work/runs/umaze_mbatch/commit.txt
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 0 1 2 --timesteps 20000 --net-arch 64 64 --out /work/runs/umaze_mbatch \
  --variants 'manager-batch-32=hsac:{"manager_batch_size":32}' 'manager-batch-16=hsac:{"manager_batch_size":16}' >> /work/runs/umaze_mbatch/log 2>&1
bash /work/runs/umaze_ddpg/run.sh
