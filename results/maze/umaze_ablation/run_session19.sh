#!/usr/bin/env bash
# run.sh LANE (ran as bash run.sh A / B, one per core, out /work/runs/abl3, runs/ copied here): the U-maze leave-one-out ablation (docs/benchmarks.md §2b) completed to 3 seeds per lever, plus worker
# hindsight (issue 11 item 5) and a rerun of the defaults' seed 0 (does today's code repeat the session-9 curve?).
# Same protocol as results/maze/umaze_ablation (20k steps, 64x64, 10 episodes every 2.5k, learning_starts 1000).
. /work/main/.venv/bin/activate; cd /work/main
one() {  # one VARIANT-SPEC SEED
  OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds $2 --timesteps 20000 \
    --net-arch 64 64 --out /work/runs/abl3 --variants "$1" >> /work/runs/abl3/lane_$LANE.log 2>&1
}
LANE=$1
if [ "$1" = A ]; then
  one hsac 0
  one 'no-fast-manager=hsac:{"manager_gradient_steps":-1}' 2
  one 'manager-lr-1e-4=hsac:{"manager_learning_rate":1e-4}' 2
  one 'target-entropy-auto=hsac:{"manager_target_entropy":"auto"}' 2
  one 'alpha-lr-default=hsac:{"manager_ent_coef_learning_rate":null}' 1
  one 'alpha-lr-default=hsac:{"manager_ent_coef_learning_rate":null}' 2
  one '+hindsight=hsac:{"worker_hindsight_fraction":0.5}' 0
  one '+replan=hsac:{"replan_on_subgoal_reached":true}' 1
  one '+replan=hsac:{"replan_on_subgoal_reached":true}' 2
else
  one 'no-bootstrap=hsac:{"worker_bootstraps_through_termination":false}' 1
  one 'no-bootstrap=hsac:{"worker_bootstraps_through_termination":false}' 2
  one 'goal-range-3=hsac:{"goal_range":3.0}' 1
  one 'goal-range-3=hsac:{"goal_range":3.0}' 2
  one '+hindsight=hsac:{"worker_hindsight_fraction":0.5}' 1
  one '+hindsight=hsac:{"worker_hindsight_fraction":0.5}' 2
  one '+zero-obs=hsac:{"hide_goal_dims_from_worker":true}' 1
  one '+zero-obs=hsac:{"hide_goal_dims_from_worker":true}' 2
fi
