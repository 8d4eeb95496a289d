algo: hsac
env: sb3_hier/PandaReach-v0
seed: 1
timesteps: 25000
n_envs: 1
env_kwargs:
  controller: JOINT_TORQUE
  horizon: 50
policy: MlpPolicy
config_file: zoo_configs/torque/hsac.yml
overrides: {}
hyperparams:
  manager_period: 10
  learning_rate: 0.001
  batch_size: 256
  buffer_size: 25000
  ent_coef: auto_0.01
  manager_kwargs:
    learning_rate: 0.001
    gradient_steps: 1
    ent_coef_learning_rate: 0.003
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 25000
    gamma: 0.95
    tau: 0.05
    sliding_windows: true
    ent_coef_max: 0.1
  worker_kwargs:
    bootstraps_through_termination: true
    env_reward_weight: 1.0
  gamma: 0.95
  tau: 0.05
  learning_starts: 1000
  policy_kwargs:
    net_arch:
    - 64
    - 64
  goal_range: 0.2
demonstrations: null
eval:
  freq: 2500
  episodes: 10
  seed: 10000
