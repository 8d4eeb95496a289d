algo: sac
env: sb3_hier/PandaPickPlace-v0
seed: 2
timesteps: 100000
n_envs: 1
env_kwargs:
  controller: OSC_POSITION
  horizon: 100
policy: MlpPolicy
config_file: zoo_configs/demos/sac.yml
overrides:
  policy_kwargs: dict(net_arch=[256, 256], layer_norm=True)
hyperparams:
  learning_rate: 0.001
  batch_size: 256
  buffer_size: 100000
  ent_coef: auto
  gamma: 0.98
  tau: 0.05
  learning_starts: 1000
  policy_kwargs:
    net_arch:
    - 256
    - 256
    layer_norm: true
demonstrations:
  episodes: 100
  action_noise: 0.1
  demo_fraction: 0.5
  bc_weight: 1.0
  bc_q_filter: false
  action_margin: 0.02
worker_from: null
eval:
  freq: 10000
  episodes: 10
  seed: 10000
