# Flat DDPG (SB3's own) with the same demonstrations as zoo_configs/demos/sac.yml: the same aids, budget and settings
# (gamma 0.98, tau 0.05, 256x256, half of every batch from 100 noisy expert episodes, behaviour cloning at weight 1),
# with DDPG's Gaussian exploration noise (10 % of the action range) in place of SAC's entropy, and lr 1e-4 as in
# zoo_configs/ddpg.yml's Lift entry: at SAC's 1e-3 its critic diverged on torque Lift (loss 0.04 -> 359 and Q ~ -actor
# loss ~ 1000, ten times the largest return, by 20k steps; 0 % success; docs/benchmarks.md).
# Read by `sb3-hier train --algo ddpg --config zoo_configs/demos/ddpg.yml`.
default: &default
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  n_envs: 1
  learning_rate: !!float 1e-4
  batch_size: 256
  buffer_size: 1000000
  noise_type: normal
  noise_std: 0.1
  gamma: 0.98
  tau: 0.05
  learning_starts: 1000
  policy_kwargs: "dict(net_arch=[256, 256])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  demonstrations: "dict(episodes=100, action_noise=0.1, demo_fraction=0.5, bc_weight=1.0, bc_q_filter=False, action_margin=0.02)"

# Lift under the seed paper's joint-torque control, as zoo_configs/demos/sac.yml's entry.
sb3_hier/PandaLift-v0:
  <<: *default
  env_kwargs: "dict(controller='JOINT_TORQUE', horizon=100, task_kwargs=dict(lift_reward=1.0))"
