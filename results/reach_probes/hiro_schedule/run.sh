#!/usr/bin/env bash
# run.sh [WAIT_PID]: OSC Reach HSAC, zoo config with HIRO's manager schedule (manager_gradient_steps=-1), seeds 0 1 2 x 15k
[ -n "$1" ] && while kill -0 $1 2>/dev/null; do sleep 15; done
. /work/main/.venv/bin/activate; cd /work/main; export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
for s in 0 1 2; do
  sb3-hier train --algo hsac --env sb3_hier/PandaReach-v0 --seed $s --config /work/main/zoo_configs/hsac.yml --out /work/runs/reach_hiro/hsac_seed$s \
    --timesteps 15000 --eval-freq 2500 --eval-episodes 10 --checkpoint --resume --threads 1 --no-progress-bar \
    --hparam manager_gradient_steps=-1 >> /work/runs/reach_hiro/seed$s.log 2>&1
done
