#!/usr/bin/env bash
# Panda Stack at Lift's configuration (issue 12, item 5; docs/experiments.md, Stack section): zoo_configs'
# PandaStack-v0 entries (OSC_POSITION, horizon 150, robosuite's staged Stack reward, gamma 0.98, lr 1e-3, tau 0.05,
# 256x256 networks, learning_starts 5000; the hierarchy with hand-displacement sub-goals of +-0.2 m, HIRO's manager
# schedule, sliding windows, the manager's alpha bounded at 0.1 and the env reward for the worker), hsac and sac, one
# seed each (seed paper: 10M steps x 5 seeds). Both train at once, one torch thread each; every evaluation (10 episodes
# every 10k steps) checkpoints model + replay buffers, and running the script again resumes them. Then the curves.
# Usage: bash results/stack.sh [RUNS_DIR]     (STEPS=... to change the budget, SEEDS="0 1 2" for more seeds)
# The committed results/stack/ are these runs (session 12), stopped at their last checkpoint and finalized with
# `--timesteps <checkpoint step>`; they replace session 9's 30k-step pair (its table stays in docs/experiments.md).
set -euo pipefail
RUNS=${1:-runs/stack}
STEPS=${STEPS:-150000}
SEEDS=${SEEDS:-0}
export OMP_NUM_THREADS=1
for seed in $SEEDS; do
  for algo in hsac sac; do
    sb3-hier train --algo "$algo" --env sb3_hier/PandaStack-v0 --seed "$seed" --out "$RUNS/${algo}_seed$seed" \
      --timesteps "$STEPS" --eval-freq 10000 --eval-episodes 10 --checkpoint --resume --no-progress-bar --threads 1 &
  done
  wait
done
sb3-hier plot "$RUNS" --out results/stack --title "Panda Stack (OSC_POSITION, horizon 150), seed(s) $SEEDS"
