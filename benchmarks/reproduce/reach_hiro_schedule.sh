#!/usr/bin/env bash
# OSC Panda Reach, HSAC with its zoo settings under two manager schedules: HIRO's (one manager gradient step per
# manager transition, manager_kwargs gradient_steps=-1) and one manager step per env step (gradient_steps=1), seeds
# 0 1 2, 25k steps (results/reach's budget), 10 episodes every 2.5k. Both schedules are set explicitly, so that the
# comparison does not follow later changes of the zoo entry. Each run resumes from its checkpoint when started
# again. Then the learning curves of both against reach.sh's flat SAC (reach_hiro_schedule_plot.py), and the
# shareable files of the HIRO-schedule runs in results/reach_probes/hiro_schedule/hsac_seed<k>.
# Usage: bash benchmarks/reproduce/reach_hiro_schedule.sh [STEPS]    (RUN_ROOT=..., default runs/; the comparison
#        needs reach.sh's runs under RUN_ROOT/reach)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
STEPS=${1:-25000}
RUNS=$RUN_ROOT/reach_hiro_schedule
OUT=results/reach_probes/hiro_schedule
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
for s in 0 1 2; do
  for schedule in "hiro:-1" "every_step:1"; do
    sb3-hier train --algo hsac --env sb3_hier/PandaReach-v0 --seed "$s" \
      --out "$RUNS/${schedule%%:*}/hsac/sb3_hier-PandaReach-v0_$s" --timesteps "$STEPS" --eval-freq 2500 \
      --eval-episodes 10 --checkpoint --resume --threads 1 --no-progress-bar \
      --hparam "manager_kwargs.gradient_steps=${schedule#*:}"
  done
done
python benchmarks/reproduce/reach_hiro_schedule_plot.py --hiro "$RUNS/hiro" --every-step "$RUNS/every_step" \
  --sac "$RUN_ROOT/reach/sac" --out "$OUT"
DEST_SUBDIR=. bash benchmarks/reproduce/collect_runs.sh "$RUNS/hiro" "$OUT" hsac
