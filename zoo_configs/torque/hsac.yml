# Paper-faithful option: the Panda tasks with joint-torque control (seed.1), otherwise identical to
# zoo_configs/hsac.yml. Expect far slower learning than OSC_POSE (robosuite's own benchmark: joint-space Lift
# took 0.3-1M steps to pass return 300 and stayed unstable). Use: --config zoo_configs/torque/hsac.yml
default: &default
  n_timesteps: !!float 1e7            # seed: 10M env steps per run
  policy: MlpPolicy
  n_envs: 1
  manager_period: 10                  # c
  learning_rate: !!float 3e-4         # worker
  batch_size: 256
  buffer_size: 1000000
  ent_coef: 0.2                       # worker entropy coefficient (fixed)
  manager_kwargs: &manager
    learning_rate: !!float 3e-4 # Table 1: 1e-4 (docs/benchmarks.md)
    gradient_steps: 1
    ent_coef_learning_rate: !!float 3e-3
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 200000
    gamma: 0.99
    tau: 0.005
  worker_kwargs: &worker
    bootstraps_through_termination: true
  gamma: 0.99
  tau: 0.005
  learning_starts: 10000
  policy_kwargs: "dict(net_arch=[256, 256])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"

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
  ent_coef: auto_0.01                 # learned worker α from 0.01: its reward is in metres, so SB3's initial 1.0
                                      # keeps it random for ~4k steps (docs/benchmarks.md)
  manager_kwargs:
    <<: *manager
    learning_rate: !!float 1e-3
    gamma: 0.95
    tau: 0.05
    sliding_windows: true       # c-step windows from every step: 10x the manager's data (docs/benchmarks.md)
    ent_coef_max: 0.1           # bound the manager's α (it ran away to 6.8 and 313 without)
  goal_range: 0.2                     # m per c = 10 steps: about what the hand covers (docs/benchmarks.md)
  worker_kwargs:
    <<: *worker
    env_reward_weight: 1.0       # under torque the worker is also paid Reach's reward (docs/benchmarks.md)
  env_kwargs: "dict(controller='JOINT_TORQUE', horizon=50)"

sb3_hier/PandaLift-v0: &panda
  <<: *default
  env_kwargs: "dict(controller='JOINT_TORQUE')"

sb3_hier/PandaPickPlace-v0:
  <<: *panda

sb3_hier/PandaStack-v0:
  <<: *panda
