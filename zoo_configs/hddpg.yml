# HierarchicalDDPG (deterministic-worker ablation) hyperparameters in rl-zoo3's format (seed paper Table 1, except the manager
# settings measured in docs/benchmarks.md; zoo_configs/table1/ keeps the paper's values).
# Read by `sb3-hier train --algo hddpg --config zoo_configs/hddpg.yml` and by
# `python -m sb3_hier.zoo train --algo hddpg --env <id> -conf zoo_configs/hddpg.yml`.
# Panda tasks use OSC_POSE (the first comparison); zoo_configs/torque/hddpg.yml is the paper-faithful JOINT_TORQUE option.
default: &default
  n_timesteps: !!float 1e7            # seed: 10M env steps per run
  policy: MlpPolicy
  n_envs: 1
  manager_period: 10                  # c
  learning_rate: !!float 3e-4         # worker
  batch_size: 256
  buffer_size: 1000000
  action_noise_std: 0.1               # worker Gaussian exploration noise (fraction of the action range)
  manager_kwargs: &manager
    learning_rate: !!float 3e-4 # Table 1: 1e-4 (docs/benchmarks.md)
    gradient_steps: 1           # as often as the worker; HIRO/Table 1: one per manager transition
    ent_coef_learning_rate: !!float 3e-3
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 200000
    gamma: 0.99
    tau: 0.005
  worker_kwargs: &worker
    bootstraps_through_termination: true   # HIRO
  gamma: 0.99
  tau: 0.005
  learning_starts: 10000
  policy_kwargs: "dict(net_arch=[256, 256])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"

sb3_hier/PointUMaze-v0: &maze
  <<: *default
  n_timesteps: !!float 2e5
  learning_starts: 1000
  policy_kwargs: "dict(net_arch=[64, 64])"   # the networks of the measured maze runs (docs/benchmarks.md)

sb3_hier/PointUMaze2x-v0:
  <<: *maze

sb3_hier/PointUMazeSparse-v0:
  <<: *maze

sb3_hier/PointMass-v0: &point
  <<: *default
  n_timesteps: !!float 2e5
  learning_starts: 1000

sb3_hier/PointMassDense-v0:
  <<: *point

# Reach: rl-zoo3's settings for reaching tasks (FetchReach / PandaReach: gamma 0.95, lr 1e-3, tau 0.05), horizon
# 50 and small networks, the same for every algorithm (docs/benchmarks.md).
sb3_hier/PandaReach-v0:
  <<: *default
  n_timesteps: !!float 3e4
  learning_starts: 1000
  learning_rate: !!float 1e-3
  gamma: 0.95
  tau: 0.05
  policy_kwargs: "dict(net_arch=[64, 64])"
  manager_kwargs:
    <<: *manager
    learning_rate: !!float 1e-3
    gamma: 0.95
    tau: 0.05
    sliding_windows: true       # c-step windows from every step: 10x the manager's data (docs/benchmarks.md)
    ent_coef_max: 0.1           # as under torque: bounds the manager's α (docs/benchmarks.md)
  worker_kwargs:
    <<: *worker
    env_reward_weight: 1.0       # as under torque: the worker is also paid Reach's reward (docs/benchmarks.md)
  env_kwargs: "dict(controller='OSC_POSITION', horizon=50)"

# Lift: the cheapest configuration measured to learn on 2 cores (docs/benchmarks.md): OSC_POSITION (the cube
# needs no wrist turn), horizon 100 (the scripted expert lifts in ~35 steps), robosuite's shaped reward plus a dense
# lifting term while grasped (`lift_reward`), gamma 0.98, rl-zoo3's robotics lr/tau.
sb3_hier/PandaLift-v0: &lift
  <<: *default
  n_timesteps: !!float 3e5
  learning_starts: 5000
  learning_rate: !!float 1e-3
  gamma: 0.98
  tau: 0.05
  manager_kwargs:
    <<: *manager
    learning_rate: !!float 1e-3
    gamma: 0.95                 # 10 manager decisions per episode
    tau: 0.05
    sliding_windows: true
    ent_coef_max: 0.1           # α ran away unbounded (0.02 -> 2.2 in 20k steps; docs/benchmarks.md)
    gradient_steps: -1          # HIRO's schedule, as hsac's Lift entry: the per-env-step one diverged there ()
  worker_kwargs:
    <<: *worker
    env_reward_weight: 1.0       # the worker is also paid Lift's reward: goals alone never taught it to grasp
  # sub-goals: hand displacement only, ±0.2 m per c = 10 steps (cube dims: the manager's goals collapsed to the box's
  # corners and drove the hand away; benchmarks.md)
  env_kwargs: "dict(controller='OSC_POSITION', horizon=100, task_kwargs=dict(lift_reward=1.0), goal_blocks=(('eef_pos', 0.2),))"

# Stack at Lift's settings: OSC_POSITION, robosuite's staged Stack reward, horizon 150 (the scripted
# expert stacks in ~75 steps).
sb3_hier/PandaStack-v0:
  <<: *lift
  env_kwargs: "dict(controller='OSC_POSITION', horizon=150, goal_blocks=(('eef_pos', 0.2),))"

# PickPlace keeps the first comparison's OSC_POSE setting until it is measured at Lift's.
sb3_hier/PandaPickPlace-v0:
  <<: *default
  env_kwargs: "dict(controller='OSC_POSE')"

sb3_hier/PointMaze_UMaze-v3: &robotics_maze      # gymnasium-robotics: Dict observations
  <<: *default
  policy: MultiInputPolicy
  n_timesteps: !!float 2e5
  learning_starts: 1000

sb3_hier/PointMaze_UMazeDense-v3:
  <<: *robotics_maze

sb3_hier/PointMaze_Medium-v3:
  <<: *robotics_maze

sb3_hier/PointMaze_MediumDense-v3:
  <<: *robotics_maze
  n_timesteps: !!float 3e5
  policy_kwargs: "dict(net_arch=[64, 64])"   # as every algorithm's entry here: the networks of the measured runs (docs/benchmarks.md)

sb3_hier/AntMaze_UMaze-v5:
  <<: *robotics_maze
  n_timesteps: !!float 1e6
