algo: hsac
env: sb3_hier/PandaReach-v0
seed: 0
timesteps: 10000
n_envs: 1
env_kwargs:
  controller: OSC_POSE
  horizon: 100
policy: MlpPolicy
config_file: /work/main/zoo_configs/hsac.yml
overrides:
  learning_starts: 1000
hyperparams:
  manager_period: 10
  learning_rate: 0.0003
  batch_size: 256
  buffer_size: 10000
  ent_coef: 0.2
  manager_learning_rate: 0.0001
  manager_batch_size: 128
  manager_buffer_size: 10000
  gamma: 0.99
  manager_gamma: 0.99
  tau: 0.005
  manager_tau: 0.005
  learning_starts: 1000
  policy_kwargs:
    net_arch:
    - 256
    - 256
eval:
  freq: 2000
  episodes: 10
  seed: 10000
