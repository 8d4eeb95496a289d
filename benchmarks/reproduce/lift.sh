#!/usr/bin/env bash
# Panda Lift at the cheapest configuration measured to learn on a 2-core machine (docs/experiments.md, Lift
# section): zoo_configs' PandaLift-v0 entries (OSC_POSITION, horizon 100, robosuite's shaped reward plus the dense
# lifting term lift_reward=1, gamma 0.98, lr 1e-3, tau 0.05, 256x256 networks, learning_starts 5000), hsac and sac,
# one seed each (seed paper: 10M steps x 5 seeds). Two processes (--jobs 2), one torch thread each; runs checkpoint
# model + replay buffers at every evaluation and resume when the script is run again. Then Table 2 at 0/5/10/15 N
# plus sensor-noise and friction columns and the scripted expert (50 episodes per cell), and the learning curves,
# written to results/lift, and the shareable part of each run folder to results/lift/runs (collect_runs.sh); the
# models stay under RUN_ROOT.
# Usage: bash benchmarks/reproduce/lift.sh    (RUN_ROOT=... for the run folders, default runs/; STEPS=... to change
#        the budget, SEEDS="0 1 2" for more seeds)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
RUNS=$RUN_ROOT/lift
STEPS=${STEPS:-300000}
SEEDS=${SEEDS:-0}
export OMP_NUM_THREADS=1
# shellcheck disable=SC2086
sb3-hier sweep --algos sac hsac --envs sb3_hier/PandaLift-v0 --seeds $SEEDS --timesteps "$STEPS" --jobs 2 \
  --eval-freq 10000 --eval-episodes 10 --out "$RUNS"
sb3-hier robustness "$RUNS" --force 0 5 10 15 --noise 0.01 --friction 0.5-1.5 --expert --episodes 50 --out results/lift
sb3-hier plot "$RUNS" --out results/lift --robustness results/lift/robustness.csv \
  --title "Panda Lift (OSC_POSITION, horizon 100, lift_reward 1), $STEPS steps"
bash benchmarks/reproduce/collect_runs.sh "$RUNS" results/lift sac hsac
