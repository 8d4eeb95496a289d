algo: ddpg
env: sb3_hier/PandaLift-v0
seed: 1
timesteps: 100000
n_envs: 1
env_kwargs:
  controller: OSC_POSITION
  horizon: 100
  task_kwargs:
    lift_reward: 1.0
policy: MlpPolicy
config_file: /work/main/zoo_configs/ddpg.yml
overrides: {}
hyperparams:
  learning_rate: 0.0001
  batch_size: 256
  buffer_size: 100000
  gamma: 0.98
  tau: 0.05
  learning_starts: 5000
  policy_kwargs:
    net_arch:
    - 256
    - 256
  action_noise: NormalActionNoise(mu=[0. 0. 0. 0.], sigma=[0.1 0.1 0.1 0.1])
eval:
  freq: 5000
  episodes: 10
  seed: 10000
