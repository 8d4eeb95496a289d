#!/usr/bin/env bash
# When the probe chain reaches its "base" control (known: the zoo config saturates, sat_zoo80k.jsonl), stop it there and
# probe HDDPG's Lift entry (worker lr 1e-3) for the same saturation instead, 15k steps
while [ ! -e /work/runs/ddpg_sat/base.log ]; do sleep 5; done
kill 1030; sleep 2; pkill -f "ddpg_sat/base"; sleep 5; rm -rf /work/runs/ddpg_sat/base /work/runs/ddpg_sat/base.log
. /work/main/.venv/bin/activate; cd /work/main; export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
sb3-hier train --algo hddpg --env sb3_hier/PandaLift-v0 --seed 0 --out /work/runs/ddpg_sat/hddpg_zoo --timesteps 15000 \
  --eval-freq 2500 --eval-episodes 10 --checkpoint --resume --threads 1 --no-progress-bar >> /work/runs/ddpg_sat/hddpg_zoo.log 2>&1
