#!/usr/bin/env bash
# DDPG on Lift: does a lower lr / wider noise avoid the saturated actor of the zoo config (lr 1e-3, N(0, 0.1))? seed 0, 15k steps
. /work/main/.venv/bin/activate; cd /work/main; export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
for v in "lr1e-4:--hparam learning_rate=1e-4" "noise0.3:--hparam noise_std=0.3" "base:"; do
  name=${v%%:*}; args=${v#*:}
  sb3-hier train --algo ddpg --env sb3_hier/PandaLift-v0 --seed 0 --out /work/runs/ddpg_sat/$name --timesteps 15000 \
    --eval-freq 2500 --eval-episodes 10 --checkpoint --resume --threads 1 --no-progress-bar $args >> /work/runs/ddpg_sat/$name.log 2>&1
  python /work/runs/ddpg_sat/sat.py /work/runs/ddpg_sat/$name/model.zip >> /work/runs/ddpg_sat/sat.jsonl 2>> /work/runs/ddpg_sat/$name.log
done
