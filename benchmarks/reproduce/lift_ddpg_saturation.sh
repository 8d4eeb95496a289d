#!/usr/bin/env bash
# Does DDPG's actor on Panda Lift saturate (|a| > 0.99 on every dim) at a lr of 1e-3, and do a lower lr or wider
# exploration noise avoid it? DDPG at lr 1e-3 (the control), at lr 1e-4, and at lr 1e-3 with N(0, 0.3) noise, and
# HDDPG's zoo entry (worker lr 1e-3) for comparison, seed 0, 15k steps each. The DDPG rates are set explicitly: the
# zoo entry's own rate is the outcome of this probe. Then the saturated fraction of each model's deterministic actions
# on 3 seeded episodes (action_saturation.py), one JSON line per model in results/lift/probes/ddpg_saturation/sat.jsonl,
# and each run's config and evaluations next to it.
# Usage: bash benchmarks/reproduce/lift_ddpg_saturation.sh    (RUN_ROOT=... for the run folders, default runs/)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
RUNS=$RUN_ROOT/lift_ddpg_saturation
OUT=results/lift/probes/ddpg_saturation
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
mkdir -p "$OUT"
: > "$OUT/sat.jsonl"
for v in "lr1e-3:ddpg:--hparam learning_rate=1e-3" "lr1e-4:ddpg:--hparam learning_rate=1e-4" \
         "noise0.3:ddpg:--hparam learning_rate=1e-3 --hparam noise_std=0.3" "hddpg_zoo:hddpg:"; do
  IFS=: read -r name algo args <<< "$v"
  # shellcheck disable=SC2086
  sb3-hier train --algo "$algo" --env sb3_hier/PandaLift-v0 --seed 0 --out "$RUNS/$name" --timesteps 15000 \
    --eval-freq 2500 --eval-episodes 10 --checkpoint --resume --threads 1 --no-progress-bar $args
  python benchmarks/reproduce/action_saturation.py "$RUNS/$name/model.zip" "$algo" >> "$OUT/sat.jsonl"
  mkdir -p "$OUT/$name"
  for f in command.txt config.yml evaluations.csv run.json; do
    if [ -f "$RUNS/$name/$f" ]; then cp "$RUNS/$name/$f" "$OUT/$name/"; fi
  done
done
