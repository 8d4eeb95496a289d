#!/usr/bin/env bash
# run.sh VARIANT SEED: MediumDense flat SAC continued to 600k with its buffer kept (issue 11: SAC's steps to 90 %).
# Seed 2 starts from its 295k checkpoint of /work/runs/md300 (zip + 300k-transition buffer, copied by grab295.sh
# before maze.py dropped it; its rows to 295k are those of ../pointmaze_medium_dense_300k/runs/sac_2.jsonl); past 300k
# the buffer keeps that size (FIFO). Seeds 0 and 1 run from scratch (buffer 600k), started in session 18 and stopped in
# session 19 once each had decided its pair (seed 0 at 355k, 90 % from 310k on; seed 1 at 315k, not at 90 %); their
# checkpoints and buffers are kept in /work/runs/md600, so the same command continues them to 600k.
# curves_vs_hsac.png / summary_vs_hsac.*: --summarise-only on a folder holding these runs and
# ../pointmaze_medium_dense_hiro_schedule/runs/hsac-hiro_*.jsonl (variant 'hsac-hiro=hsac:{"manager_gradient_steps":-1}').
# Ran as: bash run.sh sac SEED (outputs in /work/runs/md600, runs/ copied here).
. /work/main/.venv/bin/activate; cd /work/main
OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointMaze_MediumDense-v3 --env-kwargs '{"continuing_task": true}' \
  --variants $1 --seeds $2 --timesteps 600000 --eval-freq 5000 --eval-episodes 20 --net-arch 64 64 --out /work/runs/md600 --keep-buffers >> /work/runs/md600/$1_$2.log 2>&1
