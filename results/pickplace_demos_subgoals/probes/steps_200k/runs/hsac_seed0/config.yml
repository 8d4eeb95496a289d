algo: hsac
env: sb3_hier/PandaPickPlace-v0
seed: 0
timesteps: 200000
n_envs: 1
env_kwargs:
  controller: OSC_POSITION
  horizon: 100
  goal_blocks:
  - - eef_pos
    - 0.2
  - - gripper_qpos
    - 0.04
policy: MlpPolicy
config_file: zoo_configs/demos_subgoals/hsac.yml
overrides:
  policy_kwargs: dict(net_arch=[256, 256], layer_norm=True)
hyperparams:
  manager_period: 10
  learning_rate: 0.001
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto_0.01
  gamma: 0.98
  tau: 0.05
  learning_starts: 1000
  manager_kwargs:
    learning_rate: 0.001
    gradient_steps: -1
    ent_coef_learning_rate: 0.003
    ent_coef_max: 0.1
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 200000
    gamma: 0.95
    tau: 0.05
    sliding_windows: true
  worker_kwargs:
    bootstraps_through_termination: true
    env_reward_weight: 0.0
    hindsight_fraction: 0.5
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
