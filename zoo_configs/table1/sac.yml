# The seed paper's Table 1, unchanged: `sb3-hier train --algo sac --config zoo_configs/table1/sac.yml`.
# zoo_configs/sac.yml holds the project's defaults, which depart from it where docs/benchmarks.md measured why.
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
  ent_coef: 0.2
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

sb3_hier/PandaReach-v0: &panda
  <<: *default
  env_kwargs: "dict(controller='OSC_POSE')"

sb3_hier/PandaLift-v0:
  <<: *panda

sb3_hier/PandaPickPlace-v0:
  <<: *panda

sb3_hier/PandaStack-v0:
  <<: *panda
