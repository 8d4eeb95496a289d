# Flat SAC baseline (SB3's own SAC) with the worker's settings of the seed paper's Table 1 (seed.2: identical
# architectures). `sb3-hier train --algo sac --config zoo_configs/sac.yml`, or rl-zoo3's own `--algo sac`.
# Panda tasks use OSC_POSE; zoo_configs/torque/sac.yml is the paper-faithful JOINT_TORQUE option.
default: &default
  n_timesteps: !!float 1e7
  policy: MlpPolicy
  n_envs: 1
  learning_rate: !!float 3e-4
  batch_size: 256
  buffer_size: 1000000
  ent_coef: auto                      # SB3's learned entropy (Table 1's fixed 0.2: zoo_configs/table1/sac.yml)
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
  env_kwargs: "dict(controller='OSC_POSITION', horizon=100, task_kwargs=dict(lift_reward=1.0))"

# Stack at Lift's settings: OSC_POSITION, robosuite's staged Stack reward, horizon 150 (the scripted
# expert stacks in ~75 steps).
sb3_hier/PandaStack-v0:
  <<: *lift
  env_kwargs: "dict(controller='OSC_POSITION', horizon=150)"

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
  policy_kwargs: "dict(net_arch=[64, 64])"   # the networks of the measured 300k runs (docs/benchmarks.md)

sb3_hier/AntMaze_UMaze-v5:
  <<: *robotics_maze
  n_timesteps: !!float 1e6
