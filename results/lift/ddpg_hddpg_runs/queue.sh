#!/usr/bin/env bash
# queue.sh WAIT_PID ALGO SEEDS... : after WAIT_PID exits, run the given seeds one after another
p=$1; a=$2; shift 2
while kill -0 $p 2>/dev/null; do sleep 15; done
for s in "$@"; do bash /work/runs/lift_dd/run_seed.sh $a $s; done
