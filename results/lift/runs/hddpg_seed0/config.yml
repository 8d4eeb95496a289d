algo: hddpg
env: sb3_hier/PandaLift-v0
seed: 0
timesteps: 100000
n_envs: 1
env_kwargs:
  controller: OSC_POSITION
  horizon: 100
  task_kwargs:
    lift_reward: 1.0
  goal_blocks:
  - - eef_pos
    - 0.2
policy: MlpPolicy
config_file: /work/main/zoo_configs/hddpg.yml
overrides: {}
hyperparams:
  manager_period: 10
  learning_rate: 0.001
  batch_size: 256
  buffer_size: 100000
  action_noise_std: 0.1
  manager_learning_rate: 0.001
  manager_gradient_steps: -1
  manager_ent_coef_learning_rate: 0.003
  manager_target_entropy: 0.0
  worker_bootstraps_through_termination: true
  manager_batch_size: 128
  manager_buffer_size: 100000
  gamma: 0.98
  manager_gamma: 0.95
  tau: 0.05
  manager_tau: 0.05
  learning_starts: 5000
  policy_kwargs:
    net_arch:
    - 256
    - 256
  manager_sliding_windows: true
  manager_ent_coef_max: 0.1
  worker_env_reward_weight: 1.0
eval:
  freq: 5000
  episodes: 10
  seed: 10000
