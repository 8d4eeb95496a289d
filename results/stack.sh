#!/usr/bin/env bash
# Panda Stack at Lift's configuration (issue 12, item 5; docs/experiments.md, Stack section): zoo_configs'
# PandaStack-v0 entries (OSC_POSITION, horizon 150, robosuite's staged Stack reward, gamma 0.98, lr 1e-3, tau 0.05,
# 256x256 networks, learning_starts 5000; the hierarchy with hand-displacement sub-goals of +-0.2 m, the manager's
# alpha bounded at 0.1 and the env reward for the worker), hsac and sac, one seed each (seed paper: 10M steps x 5
# seeds). Two processes (--jobs 2), one torch thread each; runs checkpoint model + replay buffers at every evaluation
# and resume when the script is run again. Then the learning curves, whatever they show.
# Usage: bash results/stack.sh [RUNS_DIR]     (STEPS=... to change the budget, SEEDS="0 1 2" for more seeds)
# The committed results/stack/ ran these two runs one after the other (sb3-hier train, same arguments), 30k steps each.
set -euo pipefail
RUNS=${1:-runs/stack}
STEPS=${STEPS:-30000}
SEEDS=${SEEDS:-0}
export OMP_NUM_THREADS=1
# shellcheck disable=SC2086
sb3-hier sweep --algos sac hsac --envs sb3_hier/PandaStack-v0 --seeds $SEEDS --timesteps "$STEPS" --jobs 2 \
  --eval-freq 5000 --eval-episodes 10 --out "$RUNS"
sb3-hier plot "$RUNS" --out results/stack --title "Panda Stack (OSC_POSITION, horizon 150), $STEPS steps"
