# HierarchicalSAC with demonstrations: the Panda tasks that need them on a small budget. Each entry is the
# matching zoo_configs/hsac.yml entry (OSC_POSITION, shaped reward, gamma 0.98, lr 1e-3, tau 0.05, 256x256,
# hand-displacement sub-goals of +-0.2 m per c = 10 steps, HIRO's manager schedule, sliding windows, the manager's
# alpha bounded at 0.1, the env reward for the worker) plus `demonstrations`: 100 episodes of the scripted expert
# with Gaussian action noise (10 % of the action range), recorded into the run folder and loaded into both
# levels' buffers, half of every batch drawn from them (RLPD's symmetric sampling), the stored actions kept 0.02
# inside the action bounds (flat SAC's alpha diverges on the expert's +-1 gripper commands otherwise), and the
# behaviour-cloning loss at both levels, weight 1, on every demo row (Nair et al. 2018 without their Q-filter: it kept
# only ~15 % of the rows here and Stack was not learned with it by 60k; without it both algorithms stack,
# docs/benchmarks.md). Read by
# `sb3-hier train --algo hsac --config zoo_configs/demos/hsac.yml` (rl-zoo3 has no `demonstrations` key).
default: &default
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  n_envs: 1
  manager_period: 10
  learning_rate: !!float 1e-3
  batch_size: 256
  buffer_size: 1000000
  ent_coef: auto_0.01
  gamma: 0.98
  tau: 0.05
  learning_starts: 1000               # the demonstrations stand in for most of the random warm-up
  manager_kwargs: &manager
    learning_rate: !!float 1e-3
    gradient_steps: -1
    ent_coef_learning_rate: !!float 3e-3
    ent_coef_max: 0.1
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 200000
    gamma: 0.95
    tau: 0.05
    sliding_windows: true
  worker_kwargs: &worker
    bootstraps_through_termination: true
    env_reward_weight: 1.0
  policy_kwargs: "dict(net_arch=[256, 256])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  demonstrations: "dict(episodes=100, action_noise=0.1, demo_fraction=0.5, bc_weight=1.0, bc_q_filter=False, action_margin=0.02)"

sb3_hier/PandaStack-v0:
  <<: *default
  env_kwargs: "dict(controller='OSC_POSITION', horizon=150, goal_blocks=(('eef_pos', 0.2),))"

# Pick-and-Place at Lift's settings: OSC_POSITION, horizon 100 (the scripted expert places the cube in ~45 steps).
sb3_hier/PandaPickPlace-v0:
  <<: *default
  env_kwargs: "dict(controller='OSC_POSITION', horizon=100, goal_blocks=(('eef_pos', 0.2),))"

# Lift under the seed paper's joint-torque control (JOINT_TORQUE, its Table 2 setting), horizon 100 and the dense
# lifting term of zoo_configs/hsac.yml's Lift entry, the same hand-displacement sub-goals (+-0.2 m per 10 steps, about
# what the hand covers under torque on Reach); the expert's torque law records the demonstrations.
sb3_hier/PandaLift-v0:
  <<: *default
  ent_coef: 0.01                      # the worker's alpha fixed where flat SAC's learned one settles: learned from
                                      # 0.01 it ran away to 2 by 25k, the worker's critic loss to 4e4 and success
                                      # stayed at 0-10 % to 40k (docs/benchmarks.md)
  env_kwargs: "dict(controller='JOINT_TORQUE', horizon=100, task_kwargs=dict(lift_reward=1.0), goal_blocks=(('eef_pos', 0.2),))"
