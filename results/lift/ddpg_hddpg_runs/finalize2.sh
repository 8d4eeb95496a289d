#!/usr/bin/env bash
# finalize2.sh: stop the seed-2 runs for the session end and finalize each at its last checkpoint (resume, no steps)
pkill -f "lift_dd/queue.sh"; pkill -f -- "--out /work/runs/lift_dd/ddpg_seed2 "; pkill -f -- "--out /work/runs/lift_dd/hddpg_seed2 "
sleep 15
for a in ddpg hddpg; do
  n=$(python3 -c "import json; print(json.load(open('/work/runs/lift_dd/${a}_seed2/checkpoint/state.json'))['num_timesteps'])")
  echo "$a seed 2: finalize at $n"
  STEPS=$n bash /work/runs/lift_dd/run_seed.sh $a 2 &
done
wait
