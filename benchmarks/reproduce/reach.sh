#!/usr/bin/env bash
# The Panda Reach comparison committed in results/reach (docs/experiments.md, docs/benchmarks.md): hsac, sac, ddpg,
# hddpg x 3 seeds x 25,000 env steps (seed paper: 10M steps x 5 seeds), each with zoo_configs/' Reach settings
# (OSC_POSITION, horizon 50, lr 1e-3, gamma 0.95, tau 0.05, 64x64 networks; the hierarchies with sliding-window
# manager transitions). Two training processes (--jobs 2), one torch thread each. Then Table 2 at 0/5/10/15 N plus
# sensor-noise and friction columns and the scripted expert, 50 episodes per cell, and Figure 1, in results/reach;
# the shareable part of each run folder goes to results/reach/runs (collect_runs.sh), the models stay in RUN_ROOT.
# Usage: bash benchmarks/reproduce/reach.sh    (RUN_ROOT=... for the run folders, default runs/; STEPS=...)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
RUNS=$RUN_ROOT/reach
STEPS=${STEPS:-25000}
export OMP_NUM_THREADS=1
sb3-hier sweep --algos sac hsac ddpg hddpg --envs sb3_hier/PandaReach-v0 --seeds 0 1 2 --timesteps "$STEPS" --jobs 2 \
  --eval-freq 2500 --eval-episodes 10 --out "$RUNS"
sb3-hier robustness "$RUNS" --force 0 5 10 15 --noise 0.01 --friction 0.5-1.5 --expert --episodes 50 --out results/reach
sb3-hier plot "$RUNS" --out results/reach --robustness results/reach/robustness.csv \
  --title "Panda Reach (OSC_POSITION, horizon 50), $STEPS steps, 3 seeds"
bash benchmarks/reproduce/collect_runs.sh "$RUNS" results/reach sac hsac ddpg hddpg
