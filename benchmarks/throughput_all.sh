#!/usr/bin/env bash
# Every throughput figure of docs/benchmarks.md §1 in one command: HierarchicalSAC, SB3 SAC and sbx SAC (install the
# `bench` extra) side by side on Pendulum and on Panda Lift (joint torques and OSC_POSE), then HSAC with the env in
# a SubprocVecEnv, with and without overlap_updates_with_env. Wall clock, 2 torch threads (this machine's cores):
# run it on a quiet machine. Usage: bash benchmarks/throughput_all.sh [OUT_DIR]
set -euo pipefail
OUT=${1:-docs/results/throughput}
B=(python benchmarks/throughput.py --threads 2 --clock wall --repeats 3)
LIFT=(--env sb3_hier/PandaLift-v0 --steps 300 --warmup 50)
"${B[@]}" --env Pendulum-v1 --steps 600 --algos sac hsac-unfused hsac sbx --profile --out "$OUT/pendulum.json"
"${B[@]}" "${LIFT[@]}" --algos sac hsac sbx --profile --out "$OUT/lift_torque.json"
"${B[@]}" "${LIFT[@]}" --env-kwarg controller=OSC_POSE --algos sac hsac sbx --profile --out "$OUT/lift_osc.json"
"${B[@]}" "${LIFT[@]}" --env-kwarg controller=OSC_POSE --subproc --algos hsac hsac-overlap --profile \
  --out "$OUT/lift_osc_subproc.json"
# one torch thread for the updates leaves the second core to the env process: the case overlap is made for
"${B[@]}" "${LIFT[@]}" --threads 1 --env-kwarg controller=OSC_POSE --subproc --algos hsac hsac-overlap --profile \
  --out "$OUT/lift_osc_subproc_t1.json"
