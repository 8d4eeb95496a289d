algo: ddpg
env: sb3_hier/PandaReach-v0
seed: 1
timesteps: 10000
n_envs: 1
env_kwargs:
  controller: OSC_POSE
  horizon: 100
policy: MlpPolicy
config_file: /work/main/zoo_configs/ddpg.yml
overrides:
  learning_starts: 1000
hyperparams:
  learning_rate: 0.0003
  batch_size: 256
  buffer_size: 10000
  gamma: 0.99
  tau: 0.005
  learning_starts: 1000
  policy_kwargs:
    net_arch:
    - 256
    - 256
  action_noise: NormalActionNoise(mu=[0. 0. 0. 0. 0. 0. 0.], sigma=[0.1 0.1 0.1 0.1
    0.1 0.1 0.1])
eval:
  freq: 2000
  episodes: 10
  seed: 10000
