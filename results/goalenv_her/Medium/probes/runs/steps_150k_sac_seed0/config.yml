algo: sac
env: sb3_hier/PointMaze_Medium-v3
seed: 0
timesteps: 150000
n_envs: 1
env_kwargs: {}
policy: MultiInputPolicy
config_file: zoo_configs/her/sac.yml
overrides: {}
hyperparams:
  learning_rate: 0.0003
  batch_size: 256
  buffer_size: 150000
  ent_coef: auto
  gamma: 0.99
  tau: 0.005
  learning_starts: 1000
  replay_buffer_class: <class 'stable_baselines3.her.her_replay_buffer.HerReplayBuffer'>
  replay_buffer_kwargs:
    n_sampled_goal: 4
    goal_selection_strategy: future
  policy_kwargs:
    net_arch:
    - 256
    - 256
demonstrations: null
worker_from: null
eval:
  freq: 5000
  episodes: 20
  seed: 10000
