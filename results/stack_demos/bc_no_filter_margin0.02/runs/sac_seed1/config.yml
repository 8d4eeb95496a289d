algo: sac
env: sb3_hier/PandaStack-v0
seed: 1
timesteps: 150000
n_envs: 1
env_kwargs:
  controller: OSC_POSITION
  horizon: 150
policy: MlpPolicy
config_file: /work/wt_runs/zoo_configs/sac.yml
overrides:
  learning_starts: 1000
  demonstrations: dict(episodes=100, action_noise=0.1, demo_fraction=0.5, bc_weight=1.0,
    bc_q_filter=False, action_margin=0.02)
hyperparams:
  learning_rate: 0.001
  batch_size: 256
  buffer_size: 150000
  ent_coef: auto
  gamma: 0.98
  tau: 0.05
  learning_starts: 1000
  policy_kwargs:
    net_arch:
    - 256
    - 256
demonstrations:
  episodes: 100
  action_noise: 0.1
  demo_fraction: 0.5
  bc_weight: 1.0
  bc_q_filter: false
  action_margin: 0.02
eval:
  freq: 10000
  episodes: 10
  seed: 10000
