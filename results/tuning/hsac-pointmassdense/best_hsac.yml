# Best hsac hyperparameters for sb3_hier/PointMassDense-v0 from Optuna study 'hsac-sb3_hier-PointMassDense-v0': trial 6, value 0.9991 (success 1.0, return -8.198994051438225).
# Base entry: the config the study ran with; n_timesteps is the base config's, not the tuning budget.
# Use: sb3-hier train --algo hsac --env sb3_hier/PointMassDense-v0 --config best_hsac.yml
sb3_hier/PointMassDense-v0:
  n_timesteps: 200000.0
  policy: MlpPolicy
  n_envs: 1
  manager_period: 10
  learning_rate: 0.002698108122471712
  batch_size: 128
  buffer_size: 1000000
  ent_coef: 0.010061563650328816
  manager_learning_rate: 0.0009807621417241314
  manager_batch_size: 128
  manager_buffer_size: 200000
  gamma: 0.9955471687611704
  manager_gamma: 0.99
  tau: 0.005
  manager_tau: 0.005
  learning_starts: 500
  policy_kwargs: dict(net_arch=[64, 64])
  monitor_kwargs: dict(info_keywords=('is_success',))
  intrinsic_reward_scale: 0.5254287792252366
  manager_reward_scale: 0.23249471573417996
  relabel_threshold: -3.31218937421792
  goal_range: [1.195728, 1.195728]
