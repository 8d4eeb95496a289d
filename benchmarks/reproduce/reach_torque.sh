#!/usr/bin/env bash
# The Panda Reach comparison under the paper's joint-torque control, committed in results/reach_torque
# (docs/experiments.md): hsac, sac, ddpg, hddpg x 3 seeds x 25,000 env steps (seed paper: 10M steps x 5 seeds), each
# with zoo_configs/torque/' Reach settings (JOINT_TORQUE, horizon 50, lr 1e-3, gamma 0.95, tau 0.05, 64x64 networks;
# the hierarchies with sliding-window manager transitions). Two training processes (--jobs 2), one torch thread
# each. Then Table 2 at 0/5/10/15 N, the robustness curve to the breaking point and the scripted expert, 50 episodes
# per cell, the sensor-noise sweep, and Figure 1, in results/reach_torque; the shareable part of each run folder goes to
# results/reach_torque/runs.
# Usage: bash benchmarks/reproduce/reach_torque.sh    (RUN_ROOT=... for the run folders, default runs/; STEPS=...,
#        ALGOS=...)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
RUNS=$RUN_ROOT/reach_torque
STEPS=${STEPS:-25000}
ALGOS=${ALGOS:-sac ddpg hsac hddpg}
export OMP_NUM_THREADS=1
# shellcheck disable=SC2086
sb3-hier sweep --algos $ALGOS --envs sb3_hier/PandaReach-v0 --seeds 0 1 2 --timesteps "$STEPS" --jobs 2 \
  --config-dir zoo_configs/torque --eval-freq 2500 --eval-episodes 10 --out "$RUNS"
# the paper's 0/5/10/15 N and a sweep on the hand in 20 N steps until the best policy is below 20 % or 120 N (four
# times the weight of the Panda's 3 kg payload; success counted at any step floors near the share of episodes that
# reach the target before the first push), deterministic and sampled actions; then the HSAC workers with the manager
# frozen after its first decision against re-planning
FORCES="--force 0 5 10 15 --force-step 20 --max-force 120 --until-below 0.2 --push-body hand --episodes 50"
# shellcheck disable=SC2086
sb3-hier robustness "$RUNS" $FORCES --modes deterministic stochastic --expert --out results/reach_torque
# shellcheck disable=SC2086
sb3-hier robustness "$RUNS/hsac" $FORCES --manager replan frozen --out results/reach_torque/manager_frozen
# sensor noise on every observation entry, the manipulation protocol (sigma 0.005, then 0.01 steps up to 0.1, until the
# best policy is below 20 %); friction is not swept: nothing in Reach touches anything but the air
sb3-hier robustness "$RUNS" --force 0 --noise 0.005 --noise-step 0.01 --max-noise 0.1 --until-below 0.2 --episodes 50 \
  --expert --out results/reach_torque/noise
sb3-hier plot "$RUNS" --out results/reach_torque --robustness results/reach_torque/robustness.csv \
  --title "Panda Reach (JOINT_TORQUE, horizon 50), $STEPS steps, 3 seeds"
# shellcheck disable=SC2086
bash benchmarks/reproduce/collect_runs.sh "$RUNS" results/reach_torque $ALGOS
