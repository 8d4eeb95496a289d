#!/usr/bin/env bash
# Robustness of the Stack / Pick-and-Place models trained with demonstrations (benchmarks/reproduce/manipulation_demos.sh;
# OSC_POSITION, the controller they learned under), and of the Lift models learned under joint torque (lift_torque, the
# seed paper's Table 2 setting), to the breaking point, 50 seeded episodes per cell, the scripted
# expert as the reference row, one command per perturbation, into results/<task>_demos/robustness/<perturbation>:
# * hand: pushes on the end-effector, the Reach protocol (the paper's 0/5/10/15 N, then 20 N steps up to 120 N),
#   deterministic and sampled actions (both levels, and the HSAC worker alone under deterministic sub-goals), and the
#   HSAC workers under their re-planning manager and under the manager frozen after its first decision;
# * object: pushes on the cube in the horizontal plane (0.07 kg, 0.69 N of weight: a push with an upward part lifts
#   it by itself, which counts as success), 0.25 N steps up to 2 N, both action modes;
# * noise: Gaussian sensor noise on every observation entry, σ 0.005, then 0.01 steps up to 0.1;
# * friction: the fingers' and the cube's sliding friction scaled by 0.02, 0.05, 0.1, 0.5 and 2 (fixed per column) and
#   by U(0.5, 1.5) per episode.
# Every sweep stops at the first level where the best learned policy is below 20 %. Pushes: probability 0.1 per step,
# 5 control steps, a random direction (ForceDisturbance's defaults, as in Table 2; on the cube, in the plane). The cells are cached in each run's
# robustness.json, so running the script again only evaluates what is missing. CONFIGS=demos_subgoals evaluates the
# models manipulation_demos.sh trained with that CONFIGS (runs/TASK_demos_subgoals, into
# results/TASK_demos_subgoals/robustness). Seed paper: 10M steps x 5 seeds.
# Usage: bash benchmarks/reproduce/manipulation_robustness.sh TASK   (stack | pickplace | lift_torque; RUN_ROOT=...,
#        EPISODES=50, PERTURBATIONS="hand hand_manager_frozen object noise friction", a subset runs only those,
#        CONFIGS=demos)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
EPISODES=${EPISODES:-50}
case ${1:-} in
  stack | pickplace | lift_torque) ;;
  *) echo "usage: $0 stack|pickplace|lift_torque" >&2; exit 2 ;;
esac
CONFIGS=${CONFIGS:-demos}
if [ ! -d "zoo_configs/$CONFIGS" ]; then
  echo "CONFIGS=$CONFIGS: zoo_configs/$CONFIGS does not exist (the folder manipulation_demos.sh trained from)" >&2; exit 2
fi
RUNS=$RUN_ROOT/$1_$CONFIGS
OUT=results/$1_$CONFIGS/robustness
PERTURBATIONS=${PERTURBATIONS:-hand hand_manager_frozen object noise friction}
for p in $PERTURBATIONS; do  # refuse a misspelt name before anything runs
  case $p in
    hand | hand_manager_frozen | object | noise | friction) ;;
    *) echo "PERTURBATIONS: unknown '$p' (hand, hand_manager_frozen, object, noise or friction)" >&2; exit 2 ;;
  esac
done
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
each=(--episodes "$EPISODES" --threads 1)
common=("${each[@]}" --until-below 0.2)  # the sweeps
wanted() { [[ " $PERTURBATIONS " == *" $1 "* ]]; }
hand=(--push-body hand --force 0 5 10 15 --force-step 20 --max-force 120)
if wanted hand; then
  sb3-hier robustness "$RUNS" "${hand[@]}" --modes deterministic stochastic stochastic-worker --expert "${common[@]}" \
    --out "$OUT/hand"
fi
if wanted hand_manager_frozen; then
  sb3-hier robustness "$RUNS/hsac" "${hand[@]}" --manager replan frozen "${common[@]}" --out "$OUT/hand_manager_frozen"
fi
if wanted object; then
  sb3-hier robustness "$RUNS" --push-body object --push-directions horizontal --force-step 0.25 --max-force 2 \
    --modes deterministic stochastic --expert "${common[@]}" --out "$OUT/object"
fi
if wanted noise; then
  sb3-hier robustness "$RUNS" --force 0 --noise 0.005 --noise-step 0.01 --max-noise 0.1 --expert "${common[@]}" \
    --out "$OUT/noise"
fi
if wanted friction; then  # fixed columns, no sweep to stop
  sb3-hier robustness "$RUNS" --force 0 --friction 0.02-0.02 0.05-0.05 0.1-0.1 0.5-0.5 2-2 0.5-1.5 --expert \
    "${each[@]}" --out "$OUT/friction"
fi
