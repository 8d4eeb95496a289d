# HierarchicalDDPG (the deterministic-worker ablation) with the same demonstrations as zoo_configs/demos/hsac.yml:
# that file's manager, sub-goals and demonstration settings, with the worker's entropy replaced by Gaussian
# exploration noise (10 % of the action range). Read by `sb3-hier train --algo hddpg --config zoo_configs/demos/hddpg.yml`.
default: &default
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  n_envs: 1
  manager_period: 10
  learning_rate: !!float 1e-3
  batch_size: 256
  buffer_size: 1000000
  action_noise_std: 0.1
  gamma: 0.98
  tau: 0.05
  learning_starts: 1000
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

# Lift under the seed paper's joint-torque control, as zoo_configs/demos/hsac.yml's entry (hand-displacement sub-goals
# of +-0.2 m per 10 steps).
sb3_hier/PandaLift-v0:
  <<: *default
  env_kwargs: "dict(controller='JOINT_TORQUE', horizon=100, task_kwargs=dict(lift_reward=1.0), goal_blocks=(('eef_pos', 0.2),))"
