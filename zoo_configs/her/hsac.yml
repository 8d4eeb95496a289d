# HierarchicalSAC with hindsight at both levels on the sparse gymnasium-robotics mazes, beside zoo_configs/her/sac.yml
# (flat SAC + HerReplayBuffer) at the same budget and networks: zoo_configs/hsac.yml's maze settings with the
# GoalEnv defaults written out — HER on the manager's env goal (SB3's n_sampled_goal 4, "future"), worker hindsight
# on its sub-goals (0.5 of each batch) — HIRO's manager schedule and a manager discount of 0.9 per decision.
# Measured: benchmarks/reproduce/goalenv_her.sh, docs/benchmarks.md#sparse-pointmazes.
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
    gamma: 0.9                        # per manager transition of c = 10 steps: the worker's horizon of ~100 env steps
                                      # (0.99 ** 10). Medium maze, 3 seeds x 100k: 0.61 at the end, used by the worker
                                      # on every seed (frozen sub-goals: 0.20-0.28); 0.99 peaked near 0.6 at 30k, fell
                                      # to 0.36 and was not used (frozen: 0.28-0.38). U-maze level (docs/benchmarks.md)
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

# FetchPush: zoo_configs/her/sac.yml's Fetch settings at both levels. The env goal (achieved_goal) is the object's
# position, which random warm-up actions barely move (a measured goal range of 0.02-0.03 m), so the sub-goals are
# changes of the gripper position, observation[0:3]: the manager says where the hand goes, HER on the env goal says
# where the object should. c = 5 gives ten decisions per 50-step episode. Not measured yet.
sb3_hier/FetchPush-v4:
  <<: *default
  n_timesteps: !!float 3e5
  manager_period: 5
  goal_dims: {observation: [0, 1, 2]}
  learning_rate: !!float 1e-3
  gamma: 0.95
  tau: 0.05
  manager_kwargs:
    learning_rate: !!float 1e-3
    gradient_steps: -1
    ent_coef_learning_rate: !!float 3e-3
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 200000
    gamma: 0.95
    tau: 0.05
    her_kwargs:
      n_sampled_goal: 4
      goal_selection_strategy: future
  policy_kwargs: "dict(net_arch=[256, 256, 256])"
