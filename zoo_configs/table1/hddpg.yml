# The seed paper's Table 1, unchanged: `sb3-hier train --algo hddpg --config zoo_configs/table1/hddpg.yml`.
# zoo_configs/hddpg.yml holds the project's defaults, which depart from it where docs/benchmarks.md measured why.
# HierarchicalDDPG (deterministic-worker ablation) hyperparameters in rl-zoo3's format (seed paper Table 1).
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
    learning_rate: !!float 1e-4
    gradient_steps: -1          # one manager step per manager transition (HIRO)
    ent_coef_learning_rate: null # the manager's lr
    target_entropy: auto        # -goal_dim (SB3's default)
    batch_size: 128
    buffer_size: 200000
    gamma: 0.99
    tau: 0.005
  worker_kwargs: &worker
    bootstraps_through_termination: false
  gamma: 0.99
  tau: 0.005
  learning_starts: 10000
  policy_kwargs: "dict(net_arch=[256, 256])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"

sb3_hier/PointUMaze-v0: &maze
  <<: *default
  n_timesteps: !!float 2e5
  learning_starts: 1000
  goal_range: 3.0                     # the maze's goal box before this project widened it to 6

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
