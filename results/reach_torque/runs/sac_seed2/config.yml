algo: sac
env: sb3_hier/PandaReach-v0
seed: 2
timesteps: 25000
n_envs: 1
env_kwargs:
  controller: JOINT_TORQUE
  horizon: 50
policy: MlpPolicy
config_file: zoo_configs/torque/sac.yml
overrides: {}
hyperparams:
  learning_rate: 0.001
  batch_size: 256
  buffer_size: 25000
  ent_coef: auto
  gamma: 0.95
  tau: 0.05
  learning_starts: 1000
  policy_kwargs:
    net_arch:
    - 64
    - 64
demonstrations: null
eval:
  freq: 2500
  episodes: 10
  seed: 10000
