#!/usr/bin/env bash
# Panda Reach wall clock to 90 % deterministic success, 3 seeds, one process: SB3 SAC, sbx SAC, HSAC (its zoo entry,
# HIRO's manager schedule) and HSAC with overlap_updates_with_env (the env in a SubprocVecEnv, stepping while the
# updates run). Wall-clock figures: run it on an otherwise idle machine. sbx needs JAX: PYTHON=... names an
# interpreter that has both sbx and this package (default: python).
# Usage: bash benchmarks/reproduce/reach_time_overlap.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
PYTHON=${PYTHON:-python}
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
"$PYTHON" benchmarks/reach_time.py --algos sac sbx hsac 'hsac-overlap=hsac:{"overlap_updates_with_env": true}' \
  --seeds 0 1 2 --timesteps 20000 --eval-freq 2500 --eval-episodes 20 --out results/reach_time_overlap
