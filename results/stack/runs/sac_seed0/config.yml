algo: sac
env: sb3_hier/PandaStack-v0
seed: 0
timesteps: 80000
n_envs: 1
env_kwargs:
  controller: OSC_POSITION
  horizon: 150
policy: MlpPolicy
config_file: /work/main/zoo_configs/sac.yml
overrides: {}
hyperparams:
  learning_rate: 0.001
  batch_size: 256
  buffer_size: 80000
  ent_coef: auto
  gamma: 0.98
  tau: 0.05
  learning_starts: 5000
  policy_kwargs:
    net_arch:
    - 256
    - 256
eval:
  freq: 10000
  episodes: 10
  seed: 10000
