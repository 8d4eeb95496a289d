algo: sac
env: sb3_hier/PandaLift-v0
seed: 0
timesteps: 25000
n_envs: 1
env_kwargs:
  controller: OSC_POSE
policy: MlpPolicy
config_file: /work/main/zoo_configs/sac.yml
overrides:
  learning_starts: 5000
hyperparams:
  learning_rate: 0.0003
  batch_size: 256
  buffer_size: 25000
  ent_coef: 0.2
  gamma: 0.99
  tau: 0.005
  learning_starts: 5000
  policy_kwargs:
    net_arch:
    - 256
    - 256
eval:
  freq: 10000
  episodes: 5
  seed: 10000
