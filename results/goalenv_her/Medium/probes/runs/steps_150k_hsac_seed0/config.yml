algo: hsac
env: sb3_hier/PointMaze_Medium-v3
seed: 0
timesteps: 150000
n_envs: 1
env_kwargs: {}
policy: MultiInputPolicy
config_file: zoo_configs/her/hsac.yml
overrides:
  manager_kwargs.gamma: 0.9
hyperparams:
  manager_period: 10
  learning_rate: 0.0003
  batch_size: 256
  buffer_size: 150000
  ent_coef: 0.2
  manager_kwargs:
    learning_rate: 0.0003
    gradient_steps: -1
    ent_coef_learning_rate: 0.003
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 150000
    gamma: 0.9
    tau: 0.005
    her_kwargs:
      n_sampled_goal: 4
      goal_selection_strategy: future
  worker_kwargs:
    bootstraps_through_termination: true
    hindsight_fraction: 0.5
  gamma: 0.99
  tau: 0.005
  learning_starts: 1000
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
