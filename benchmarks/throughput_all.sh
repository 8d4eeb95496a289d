#!/usr/bin/env bash
# Every throughput figure of docs/benchmarks.md §1c in one command: HierarchicalSAC (hsac = the default autograd step,
# §1c's `hsac-autograd`; hsac-closed-form = fused_updates="auto", §1c's `hsac`; hsac-overlap =
# overlap_updates_with_env in a SubprocVecEnv with the closed-form step), SB3 SAC and sbx SAC
# (install the `bench` extra) side by side on Pendulum and Panda Lift (joint torques and OSC_POSE). The Lift runs are
# repeated with GOMP_SPINCOUNT=20000, which stops torch's idle OpenMP thread from spinning on the env process's core.
# Wall clock, 2 torch threads (this machine's cores): run it on a quiet machine.
# Usage: bash benchmarks/throughput_all.sh [OUT_DIR]
set -euo pipefail
OUT=${1:-docs/results/throughput/closed_form}
B=(python benchmarks/throughput.py --threads 2 --clock wall --repeats 3 --profile)
LIFT=(--env sb3_hier/PandaLift-v0 --steps 300 --warmup 50)
"${B[@]}" --env Pendulum-v1 --steps 600 --algos sac hsac hsac-closed-form sbx --out "$OUT/pendulum.json"
"${B[@]}" "${LIFT[@]}" --algos sac hsac hsac-closed-form hsac-overlap sbx --out "$OUT/lift_torque.json"
"${B[@]}" "${LIFT[@]}" --env-kwarg controller=OSC_POSE --algos sac hsac hsac-closed-form hsac-overlap sbx \
  --out "$OUT/lift_osc.json"
GOMP_SPINCOUNT=20000 "${B[@]}" "${LIFT[@]}" --algos sac hsac-closed-form hsac-overlap sbx --out "$OUT/lift_torque_spin20k.json"
GOMP_SPINCOUNT=20000 "${B[@]}" "${LIFT[@]}" --env-kwarg controller=OSC_POSE --algos sac hsac-closed-form hsac-overlap sbx \
  --out "$OUT/lift_osc_spin20k.json"
