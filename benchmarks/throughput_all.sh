#!/usr/bin/env bash
# Every throughput figure of docs/benchmarks.md section 1 in one command: HierarchicalSAC (hsac: the defaults;
# hsac-overlap: overlap_updates_with_env, the env in a SubprocVecEnv), SB3 SAC and sbx SAC (install the `bench`
# extra) side by side on Pendulum and Panda Lift (joint torques and OSC_POSE). The Lift runs are repeated with
# GOMP_SPINCOUNT=20000, which stops torch's idle OpenMP thread from spinning on the env process's core.
# Wall clock, 2 torch threads (a 2-core machine's cores): run it on a quiet machine.
# Usage: bash benchmarks/throughput_all.sh [OUT_DIR]    (default: $RUN_ROOT/throughput, RUN_ROOT default runs/)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-${RUN_ROOT:-runs}/throughput}
B=(python benchmarks/throughput.py --threads 2 --clock wall --repeats 3 --profile)
LIFT=(--env sb3_hier/PandaLift-v0 --steps 300 --warmup 50)
"${B[@]}" --env Pendulum-v1 --steps 600 --algos sac hsac sbx --out "$OUT/pendulum.json"
"${B[@]}" "${LIFT[@]}" --algos sac hsac hsac-overlap sbx --out "$OUT/lift_torque.json"
"${B[@]}" "${LIFT[@]}" --env-kwarg controller=OSC_POSE --algos sac hsac hsac-overlap sbx --out "$OUT/lift_osc.json"
GOMP_SPINCOUNT=20000 "${B[@]}" "${LIFT[@]}" --algos sac hsac hsac-overlap sbx --out "$OUT/lift_torque_spin20k.json"
GOMP_SPINCOUNT=20000 "${B[@]}" "${LIFT[@]}" --env-kwarg controller=OSC_POSE --algos sac hsac hsac-overlap sbx \
  --out "$OUT/lift_osc_spin20k.json"
