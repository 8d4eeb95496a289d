# Best hsac hyperparameters for sb3_hier/PandaReach-v0 from Optuna study 'hsac-sb3_hier-PandaReach-v0': trial 0, value 0.1009 (success 0.1, return 11.275871155730055).
# Base entry: the config the study ran with; n_timesteps is the base config's, not the tuning budget.
# Use: sb3-hier train --algo hsac --env sb3_hier/PandaReach-v0 --config best_hsac.yml
sb3_hier/PandaReach-v0:
  n_timesteps: 10000000.0
  policy: MlpPolicy
  n_envs: 1
  manager_period: 5
  learning_rate: 0.0002288113668475521
  batch_size: 64
  buffer_size: 1000000
  ent_coef: auto
  manager_learning_rate: 0.0002042381402566495
  manager_batch_size: 128
  manager_buffer_size: 200000
  gamma: 0.9874871936308647
  manager_gamma: 0.99
  tau: 0.005
  manager_tau: 0.005
  learning_starts: 500
  policy_kwargs: dict(net_arch=[64, 64])
  monitor_kwargs: dict(info_keywords=('is_success',))
  env_kwargs: dict(controller='OSC_POSE')
  intrinsic_reward_scale: 0.10975815419380158
  manager_reward_scale: 0.46263628414755864
  relabel_threshold: 1.7434201067931685
  goal_range: [0.056419, 0.056419, 0.056419]
