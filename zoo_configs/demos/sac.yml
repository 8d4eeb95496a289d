# Flat SAC with the same demonstrations as zoo_configs/demos/hsac.yml (the same aids, budget and settings: the
# zoo_configs/sac.yml entry plus `demonstrations`). Read by `sb3-hier train --algo sac --config zoo_configs/demos/sac.yml`.
default: &default
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  n_envs: 1
  learning_rate: !!float 1e-3
  batch_size: 256
  buffer_size: 1000000
  ent_coef: auto
  gamma: 0.98
  tau: 0.05
  learning_starts: 1000
  policy_kwargs: "dict(net_arch=[256, 256])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  demonstrations: "dict(episodes=100, action_noise=0.1, demo_fraction=0.5, bc_weight=1.0, bc_q_filter=False, action_margin=0.02)"

sb3_hier/PandaStack-v0:
  <<: *default
  env_kwargs: "dict(controller='OSC_POSITION', horizon=150)"

# LayerNorm critics (LayerNormSACPolicy): with plain critics alpha and the critic ran away on 1 of 3 seeds (0 % there,
# 94 / 96 % on the others); with the norm 98 / 98 / 100 % of 50 final episodes at 100k, 90 % by 10k-20k.
sb3_hier/PandaPickPlace-v0:
  <<: *default
  policy_kwargs: "dict(net_arch=[256, 256], layer_norm=True)"
  env_kwargs: "dict(controller='OSC_POSITION', horizon=100)"

# Lift under the seed paper's joint-torque control (JOINT_TORQUE: 7 joint torques + gripper, the setting of its
# Table 2), horizon 100 and the dense lifting term of zoo_configs/sac.yml's Lift entry; the expert's Cartesian PD law
# through the Jacobian records the demonstrations (99 of the 100 recorded episodes lift the cube at 10 % action noise).
sb3_hier/PandaLift-v0:
  <<: *default
  env_kwargs: "dict(controller='JOINT_TORQUE', horizon=100, task_kwargs=dict(lift_reward=1.0))"
