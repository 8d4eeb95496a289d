#!/usr/bin/env bash
# Reach wall clock to 90 %, 3 seeds, one run of the script, idle machine (issue 12's target): SB3 SAC, sbx SAC, HSAC
# (zoo entry: HIRO's schedule), HSAC with overlap_updates_with_env (env in a SubprocVecEnv), and that with the closed-form step
cd /work/main
OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 /work/sbxvenv/bin/python benchmarks/reach_time.py --algos sac sbx hsac \
  'hsac-overlap=hsac:{"overlap_updates_with_env":true}' 'hsac-overlap-fused=hsac:{"overlap_updates_with_env":true,"fused_updates":"auto"}' \
  --seeds 0 1 2 --timesteps 20000 --eval-freq 2500 --eval-episodes 20 --out results/reach_time_overlap > /work/runs/reach_time3/log.txt 2>&1
