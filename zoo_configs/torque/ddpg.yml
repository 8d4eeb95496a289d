# Paper-faithful option: the Panda tasks with joint-torque control (seed.1), otherwise identical to
# zoo_configs/ddpg.yml. Expect far slower learning than OSC_POSE (robosuite's own benchmark: joint-space Lift
# took 0.3-1M steps to pass return 300 and stayed unstable). Use: --config zoo_configs/torque/ddpg.yml
default: &default
  n_timesteps: !!float 1e7
  policy: MlpPolicy
  n_envs: 1
  learning_rate: !!float 3e-4
  batch_size: 256
  buffer_size: 1000000
  noise_type: normal                  # Gaussian exploration noise, as the hddpg worker
  noise_std: 0.1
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
  env_kwargs: "dict(controller='JOINT_TORQUE', horizon=50)"

sb3_hier/PandaLift-v0: &panda
  <<: *default
  env_kwargs: "dict(controller='JOINT_TORQUE')"

sb3_hier/PandaPickPlace-v0:
  <<: *panda

sb3_hier/PandaStack-v0:
  <<: *panda
