# Flat SAC with SB3's HerReplayBuffer on sparse gymnasium-robotics GoalEnvs: what an SB3 user runs on a GoalEnv
# (rl-zoo3's recipe: n_sampled_goal 4, "future"), otherwise zoo_configs/sac.yml's maze settings, so that it is
# compared with zoo_configs/her/hsac.yml at the same budget and networks. Measured on the mazes:
# benchmarks/reproduce/goalenv_her.sh, docs/benchmarks.md#sparse-pointmazes.
# `sb3-hier train --algo sac --config zoo_configs/her/sac.yml ...`
default: &default
  n_timesteps: !!float 1e5
  policy: MultiInputPolicy
  n_envs: 1
  learning_rate: !!float 3e-4
  batch_size: 256
  buffer_size: 1000000
  ent_coef: auto
  gamma: 0.99
  tau: 0.005
  learning_starts: 1000                # more than a U-maze episode (300 steps): HER samples finished episodes only
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(n_sampled_goal=4, goal_selection_strategy='future')"
  policy_kwargs: "dict(net_arch=[256, 256])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"

sb3_hier/PointMaze_UMaze-v3:
  <<: *default

sb3_hier/PointMaze_Medium-v3:
  <<: *default

# FetchPush: the settings of SAC + HER on the Fetch tasks in rl-zoo3 and the HER literature (gamma 0.95, lr 1e-3,
# tau 0.05, 3 x 256 networks); 50-step episodes. Not measured yet.
sb3_hier/FetchPush-v4:
  <<: *default
  n_timesteps: !!float 3e5
  learning_rate: !!float 1e-3
  gamma: 0.95
  tau: 0.05
  policy_kwargs: "dict(net_arch=[256, 256, 256])"
