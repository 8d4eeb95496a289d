algo: hsac
env: sb3_hier/PandaReach-v0
seed: 1
timesteps: 25000
n_envs: 1
env_kwargs:
  controller: OSC_POSITION
  horizon: 50
policy: MlpPolicy
config_file: /work/main/zoo_configs/hsac.yml
overrides:
  manager_gradient_steps: -1
hyperparams:
  manager_period: 10
  learning_rate: 0.001
  batch_size: 256
  buffer_size: 25000
  ent_coef: auto_0.01
  manager_learning_rate: 0.001
  manager_gradient_steps: -1
  manager_ent_coef_learning_rate: 0.003
  manager_target_entropy: 0.0
  worker_bootstraps_through_termination: true
  manager_batch_size: 128
  manager_buffer_size: 25000
  gamma: 0.95
  manager_gamma: 0.95
  tau: 0.05
  manager_tau: 0.05
  learning_starts: 1000
  policy_kwargs:
    net_arch:
    - 64
    - 64
  manager_sliding_windows: true
  goal_range: 0.2
  manager_ent_coef_max: 0.1
  worker_env_reward_weight: 1.0
eval:
  freq: 2500
  episodes: 10
  seed: 10000
