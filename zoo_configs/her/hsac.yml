# HierarchicalSAC with hindsight at both levels on the sparse gymnasium-robotics mazes, beside zoo_configs/her/sac.yml
# (flat SAC + HerReplayBuffer) at the same budget and networks: zoo_configs/hsac.yml's maze settings with the
# GoalEnv defaults written out — HER on the manager's env goal (SB3's n_sampled_goal 4, "future"), worker hindsight
# on its sub-goals (0.5 of each batch) — and HIRO's manager schedule. Measured: benchmarks/reproduce/goalenv_her.sh,
# docs/benchmarks.md#sparse-pointmazes.
# `sb3-hier train --algo hsac --config zoo_configs/her/hsac.yml ...`
default: &default
  n_timesteps: !!float 1e5
  policy: MultiInputPolicy
  n_envs: 1
  manager_period: 10                  # c
  learning_rate: !!float 3e-4         # worker
  batch_size: 256
  buffer_size: 1000000
  ent_coef: 0.2                       # worker entropy coefficient (fixed)
  manager_kwargs:
    learning_rate: !!float 3e-4
    gradient_steps: -1                # HIRO's schedule, one manager update per manager transition: U-maze 3 seeds at
                                      # 80 % by 15k/40k/20k, 0.81 at 50k (SAC + HER 0.75), at flat SAC's cost per step;
                                      # one update per env step (the library default) reached 0.85 at 10k and fell to
                                      # 0.35 by 25k on seed 0, at 2.6x the cost (docs/benchmarks.md)
    ent_coef_learning_rate: !!float 3e-3
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 200000
    gamma: 0.99
    tau: 0.005
    her_kwargs:                       # the GoalEnv default ("auto"), written out
      n_sampled_goal: 4
      goal_selection_strategy: future
  worker_kwargs:
    bootstraps_through_termination: true   # HIRO
    hindsight_fraction: 0.5           # the GoalEnv default ("auto"), written out
  gamma: 0.99
  tau: 0.005
  learning_starts: 1000
  policy_kwargs: "dict(net_arch=[256, 256])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"

sb3_hier/PointMaze_UMaze-v3:
  <<: *default

sb3_hier/PointMaze_Medium-v3:
  <<: *default
