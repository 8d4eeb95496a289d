#!/usr/bin/env bash
# Sparse goal-conditioned tasks as SB3 users run them: flat SAC with SB3's HerReplayBuffer (rl-zoo3's recipe,
# n_sampled_goal 4, "future": zoo_configs/her/sac.yml) against HierarchicalSAC with hindsight at both levels (HER on
# the manager's env goal, worker hindsight on its sub-goals: zoo_configs/her/hsac.yml), same networks and budget, on
# the sparse sb3_hier/PointMaze_UMaze-v3 and sb3_hier/PointMaze_Medium-v3 (reward 1 at the goal, where the episode
# ends; a random goal cell per episode) and, with ENVS=FetchPush, sb3_hier/FetchPush-v4 (50-step episodes, HSAC's
# sub-goals on the gripper position): 3 seeds x 50k steps on the U-maze, 100k on the Medium maze and 300k on
# FetchPush, 20 deterministic evaluation episodes every 5k. Every run checkpoints model + replay buffers at each evaluation and
# resumes from there when the script is run again (finished runs are skipped); two runs at a time, one torch thread each. Then the final evaluations, the
# hierarchy's manager ablation and the learning curves in results/goalenv_her/<maze>; the run folders and their logs
# stay under RUN_ROOT.
# Usage: bash benchmarks/reproduce/goalenv_her.sh    (RUN_ROOT=... for the run folders, default runs/;
#        UMAZE_STEPS=50000, MEDIUM_STEPS=100000, FETCH_STEPS=300000, ENVS="UMaze Medium" (or FetchPush),
#        SEEDS="0 1 2", JOBS=2)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
RUNS=$RUN_ROOT/goalenv_her
UMAZE_STEPS=${UMAZE_STEPS:-50000}
MEDIUM_STEPS=${MEDIUM_STEPS:-100000}
FETCH_STEPS=${FETCH_STEPS:-300000}
ENVS=${ENVS:-UMaze Medium}
SEEDS=${SEEDS:-0 1 2}
JOBS=${JOBS:-2}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000

env_name() {  # UMaze | Medium | FetchPush -> the id after sb3_hier/
  case $1 in
    FetchPush) echo FetchPush-v4 ;;
    *) echo "PointMaze_$1-v3" ;;
  esac
}

steps_for() {  # the task's budget
  case $1 in
    UMaze) echo "$UMAZE_STEPS" ;;
    Medium) echo "$MEDIUM_STEPS" ;;
    FetchPush) echo "$FETCH_STEPS" ;;
  esac
}

for maze in $ENVS; do  # refuse a misspelt task before anything runs
  case $maze in
    UMaze | Medium | FetchPush) ;;
    *) echo "ENVS: unknown task '$maze' (UMaze, Medium or FetchPush)" >&2; exit 2 ;;
  esac
done

mkdir -p "$RUNS/logs"

train() {  # algo task seed steps
  local name
  name=$(env_name "$2")
  sb3-hier train --algo "$1" --env "sb3_hier/$name" --seed "$3" --config "zoo_configs/her/$1.yml" --timesteps "$4" \
    --eval-freq 5000 --eval-episodes 20 --checkpoint --resume --no-progress-bar --out "$RUNS/$1/${name}_$3" \
    >> "$RUNS/logs/$1_${name}_$3.log" 2>&1
}

pids=()
for maze in $ENVS; do
  steps=$(steps_for "$maze")
  for seed in $SEEDS; do
    for algo in sac hsac; do
      while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do sleep 1; done
      train "$algo" "$maze" "$seed" "$steps" &
      pids+=($!)
    done
  done
done
# a failed run does not stop the others; it is reported at the end (its log is in $RUNS/logs)
failed=0
for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
# then per run 50 deterministic episodes of the final model, and for the hierarchy the manager ablation (the same
# worker with zero, random and frozen sub-goals); the sparse mazes plateau near 80 % within a 300 / 600-step episode,
# so steps are counted to 0.8
for maze in $ENVS; do
  out=results/goalenv_her/$maze
  name=$(env_name "$maze")
  mkdir -p "$out"
  for seed in $SEEDS; do
    for algo in sac hsac; do
      sb3-hier evaluate "$RUNS/$algo/${name}_$seed" --episodes 50 --out "$out/final_${algo}_seed$seed.csv"
    done
    sb3-hier evaluate "$RUNS/hsac/${name}_$seed" --manager-ablation --episodes 50 \
      --out "$out/manager_ablation_seed$seed.csv"
  done
  # shellcheck disable=SC2086
  sb3-hier plot $RUNS/sac/${name}_* $RUNS/hsac/${name}_* --out "$out" \
    --threshold 0.8 --title "Sparse $name: SAC + HerReplayBuffer vs HierarchicalSAC with hindsight"
done
if [ "$failed" -ne 0 ]; then
  echo "some runs failed: see $RUNS/logs" >&2
  exit 1
fi
