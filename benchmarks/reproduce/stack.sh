#!/usr/bin/env bash
# Panda Stack at Lift's configuration (docs/experiments.md, Stack section): zoo_configs' PandaStack-v0 entries
# (OSC_POSITION, horizon 150, robosuite's staged Stack reward, gamma 0.98, lr 1e-3, tau 0.05, 256x256 networks,
# learning_starts 5000; the hierarchy with hand-displacement sub-goals of +-0.2 m, HIRO's manager schedule, sliding
# windows, the manager's alpha bounded at 0.1 and the env reward for the worker), hsac and sac, one seed each (seed
# paper: 10M steps x 5 seeds). Both train at once, one torch thread each; every evaluation (10 episodes every 10k
# steps) checkpoints model + replay buffers, and running the script again resumes them. A run stopped early is
# finalized at its last checkpoint by running it again with STEPS=<that checkpoint's step>. Then the curves, and
# the shareable part of each run folder in results/stack/runs (collect_runs.sh).
# Usage: bash benchmarks/reproduce/stack.sh    (RUN_ROOT=... for the run folders, default runs/; STEPS=..., SEEDS=...)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
RUNS=$RUN_ROOT/stack
STEPS=${STEPS:-150000}
SEEDS=${SEEDS:-0}
export OMP_NUM_THREADS=1
for seed in $SEEDS; do
  for algo in hsac sac; do
    sb3-hier train --algo "$algo" --env sb3_hier/PandaStack-v0 --seed "$seed" \
      --out "$RUNS/$algo/sb3_hier-PandaStack-v0_$seed" --timesteps "$STEPS" --eval-freq 10000 --eval-episodes 10 \
      --checkpoint --resume --no-progress-bar --threads 1 &
  done
  wait
done
sb3-hier plot "$RUNS" --out results/stack --title "Panda Stack (OSC_POSITION, horizon 150), seed(s) $SEEDS"
bash benchmarks/reproduce/collect_runs.sh "$RUNS" results/stack hsac sac
