#!/usr/bin/env bash
# Stack and Pick-and-Place with demonstrations: the zoo_configs/demos entries (each task's zoo entry plus 100 episodes
# of the scripted expert with 10 % action noise, recorded into the run folder, half of every batch drawn from them,
# behaviour cloning without the Q-filter, demo actions 0.02 inside the bounds, learning_starts 1000), hsac and sac side by side, one torch thread each; every evaluation (10 deterministic and 10
# stochastic episodes every 10k steps) checkpoints model + replay buffers (demonstrations included), so running the
# script again resumes. Then the curves, the shareable part of each run folder, and the manager ablation of every
# HSAC seed (sb3-hier evaluate --manager-ablation, 50 episodes per mode) and the sub-goal timeline of two episodes of
# HSAC seed 0, and 50 deterministic episodes of every final model. Seed paper: 10M steps x 5 seeds.
# lift_torque is Lift under the seed paper's joint-torque control, the checkpoints of its Table 2 (its entry in the demos
# configs names JOINT_TORQUE).
# ALGOS="hddpg ddpg" trains those instead of hsac and sac (zoo_configs/demos has them for lift_torque); the curves plot
# every algorithm in the task's run folder. CONFIGS=demos_subgoals (a folder of zoo_configs/, default demos) trains
# from that folder's entries instead, into runs/TASK_demos_subgoals and results/TASK_demos_subgoals; demos_subgoals has
# hsac only (the worker paid for its sub-goals alone), so it goes with ALGOS=hsac.
# Usage: bash benchmarks/reproduce/manipulation_demos.sh TASK   (stack | pickplace | lift_torque; RUN_ROOT=..., STEPS=...,
#        SEEDS=..., ALGOS=..., CONFIGS=...)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
STEPS=${STEPS:-60000}
SEEDS=${SEEDS:-0 1 2}
ALGOS=${ALGOS:-hsac sac}
CONFIGS=${CONFIGS:-demos}
for algo in $ALGOS; do  # a misspelt name stops the script before any run starts
  case $algo in
    hsac | sac | hddpg | ddpg) ;;
    *) echo "ALGOS: unknown '$algo' (hsac, sac, hddpg or ddpg)" >&2; exit 2 ;;
  esac
  if [ ! -f "zoo_configs/$CONFIGS/$algo.yml" ]; then
    echo "CONFIGS=$CONFIGS: zoo_configs/$CONFIGS/$algo.yml does not exist (ALGOS has '$algo')" >&2; exit 2
  fi
done
case ${1:-} in
  stack) env=sb3_hier/PandaStack-v0; title="Panda Stack (OSC_POSITION, horizon 150) with 100 demonstrations" ;;
  pickplace) env=sb3_hier/PandaPickPlace-v0; title="Panda Pick-and-Place (OSC_POSITION, horizon 100) with 100 demonstrations" ;;
  lift_torque) env=sb3_hier/PandaLift-v0; title="Panda Lift (JOINT_TORQUE, horizon 100) with 100 demonstrations" ;;
  *) echo "usage: $0 stack|pickplace|lift_torque" >&2; exit 2 ;;
esac
[ "$CONFIGS" = demos ] || title+=", zoo_configs/$CONFIGS"
RUNS=$RUN_ROOT/$1_$CONFIGS
OUT=results/$1_$CONFIGS
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
slug=${env//\//-}
for seed in $SEEDS; do
  for algo in $ALGOS; do
    sb3-hier train --algo "$algo" --env "$env" --seed "$seed" --config "zoo_configs/$CONFIGS/$algo.yml" \
      --out "$RUNS/$algo/${slug}_$seed" --timesteps "$STEPS" --eval-freq 10000 --eval-episodes 10 \
      --checkpoint --resume --no-progress-bar --threads 1 &
  done
  wait
done
sb3-hier plot "$RUNS" --out "$OUT" --title "$title, seeds $SEEDS"
# shellcheck disable=SC2086  # one argument per algorithm
bash benchmarks/reproduce/collect_runs.sh "$RUNS" "$OUT" $ALGOS
for seed in $SEEDS; do
  for algo in $ALGOS; do  # 50 deterministic episodes of the final model: success at any step and at the end
    sb3-hier evaluate "$RUNS/$algo/${slug}_$seed" --episodes 50 --out "$OUT/final_eval_${algo}_seed$seed.csv"
  done
  for algo in $ALGOS; do  # the hierarchies: does success drop without the manager?
    case $algo in
      hsac) ablation="$OUT/manager_ablation_seed$seed.csv" ;;  # the name the committed results already have
      hddpg) ablation="$OUT/manager_ablation_hddpg_seed$seed.csv" ;;
      *) continue ;;
    esac
    sb3-hier evaluate "$RUNS/$algo/${slug}_$seed" --manager-ablation --episodes 50 --out "$ablation"
  done
done
if [[ " $ALGOS " == *" hsac "* ]]; then
  sb3-hier plot-subgoals "$RUNS/hsac/${slug}_0" --episodes 2 --out "$OUT/subgoals_hsac_seed0.png"
fi
