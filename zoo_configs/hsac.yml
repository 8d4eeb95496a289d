# HierarchicalSAC hyperparameters in rl-zoo3's format (seed paper Table 1, except the manager
# settings measured in docs/benchmarks.md; zoo_configs/table1/ keeps the paper's values).
# Read by `sb3-hier train --algo hsac --config zoo_configs/hsac.yml` and by
# `python -m sb3_hier.zoo train --algo hsac --env <id> -conf zoo_configs/hsac.yml`.
# Panda tasks use OSC_POSE (the first comparison); zoo_configs/torque/hsac.yml is the paper-faithful JOINT_TORQUE option.
default: &default
  n_timesteps: !!float 1e7            # seed: 10M env steps per run
  policy: MlpPolicy
  n_envs: 1
  manager_period: 10                  # c
  learning_rate: !!float 3e-4         # worker
  batch_size: 256
  buffer_size: 1000000
  ent_coef: 0.2                       # worker entropy coefficient (fixed)
  manager_kwargs: &manager
    learning_rate: !!float 3e-4 # Table 1: 1e-4 (docs/benchmarks.md)
    gradient_steps: 1           # as often as the worker; HIRO/Table 1: one per manager transition
    ent_coef_learning_rate: !!float 3e-3
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 200000
    gamma: 0.99
    tau: 0.005
  worker_kwargs: &worker
    bootstraps_through_termination: true   # HIRO
  gamma: 0.99
  tau: 0.005
  learning_starts: 10000
  policy_kwargs: "dict(net_arch=[256, 256])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"

sb3_hier/PointUMaze-v0: &maze
  <<: *default
  n_timesteps: !!float 2e5
  learning_starts: 1000
  policy_kwargs: "dict(net_arch=[64, 64])"   # the networks of the measured maze runs (docs/benchmarks.md)

sb3_hier/PointUMaze2x-v0:
  <<: *maze
  # uniform sub-goals for the first 20k steps: 3 of 3 seeds at 90 % in 10k-20k, the defaults 0 of 1 in 50k (docs/benchmarks.md)
  manager_kwargs:
    <<: *manager
    random_subgoal_steps: 20000

sb3_hier/PointUMazeSparse-v0:
  <<: *maze

sb3_hier/PointMass-v0: &point
  <<: *default
  n_timesteps: !!float 2e5
  learning_starts: 1000

sb3_hier/PointMassDense-v0:
  <<: *point

# Reach: rl-zoo3's settings for reaching tasks (FetchReach / PandaReach: gamma 0.95, lr 1e-3, tau 0.05), horizon
# 50 and small networks, the same for every algorithm (docs/benchmarks.md).
sb3_hier/PandaReach-v0:
  <<: *default
  n_timesteps: !!float 3e4
  learning_starts: 1000
  learning_rate: !!float 1e-3
  gamma: 0.95
  tau: 0.05
  policy_kwargs: "dict(net_arch=[64, 64])"
  ent_coef: auto_0.01                 # learned worker α from 0.01: its reward is in metres, so SB3's initial 1.0
                                      # keeps it random for ~4k steps (docs/benchmarks.md)
  manager_kwargs:
    <<: *manager
    learning_rate: !!float 1e-3
    gamma: 0.95
    tau: 0.05
    sliding_windows: true       # c-step windows from every step: 10x the manager's data (docs/benchmarks.md)
    gradient_steps: -1          # HIRO's schedule, as Lift: 90 % at 10k/7.5k/5k on seeds 0-2 (per env step:
    ent_coef_max: 0.1           # as under torque: bounds the manager's α (docs/benchmarks.md)
                                      # 12.5k/7.5k/10k), 100 % at 25k on both, at 0.95x SB3 SAC's steps/s
                                      # (per env step: 0.51x); benchmarks.md
  goal_range: 0.2                     # m per c = 10 steps: about what the hand covers (docs/benchmarks.md)
  worker_kwargs:
    <<: *worker
    env_reward_weight: 1.0       # as under torque: the worker is also paid Reach's reward (docs/benchmarks.md)
  env_kwargs: "dict(controller='OSC_POSITION', horizon=50)"

# Lift: the cheapest configuration measured to learn on 2 cores (docs/benchmarks.md): OSC_POSITION (the cube
# needs no wrist turn), horizon 100 (the scripted expert lifts in ~35 steps), robosuite's shaped reward plus a dense
# lifting term while grasped (`lift_reward`), gamma 0.98, rl-zoo3's robotics lr/tau.
sb3_hier/PandaLift-v0: &lift
  <<: *default
  n_timesteps: !!float 3e5
  learning_starts: 5000
  learning_rate: !!float 1e-3
  gamma: 0.98
  tau: 0.05
  ent_coef: auto_0.01                 # as Reach: learned worker α from 0.01 (metre-scale intrinsic reward)
  manager_kwargs:
    <<: *manager
    learning_rate: !!float 1e-3
    gamma: 0.95                 # 10 manager decisions per episode
    tau: 0.05
    sliding_windows: true
    ent_coef_max: 0.1           # α ran away unbounded (0.02 -> 2.2 in 20k steps; docs/benchmarks.md)
    gradient_steps: -1          # HIRO's schedule, one manager update per manager transition (10x fewer than
                                      # per env step): 3 of 3 seeds learned Lift, Q ~ 5-10 to 110k; the per-env-step
                                      # schedule's one run diverged at 66k (Q ~ 14 000; docs/benchmarks.md)
  worker_kwargs:
    <<: *worker
    env_reward_weight: 1.0       # the worker is also paid Lift's reward: goals alone never taught it to grasp
  # sub-goals: hand displacement only, ±0.2 m per c = 10 steps (cube dims: the manager's goals collapsed to the box's
  # corners and drove the hand away; benchmarks.md)
  env_kwargs: "dict(controller='OSC_POSITION', horizon=100, task_kwargs=dict(lift_reward=1.0), goal_blocks=(('eef_pos', 0.2),))"

# Stack at Lift's settings: OSC_POSITION, robosuite's staged Stack reward, horizon 150 (the scripted
# expert stacks in ~75 steps).
sb3_hier/PandaStack-v0:
  <<: *lift
  env_kwargs: "dict(controller='OSC_POSITION', horizon=150, goal_blocks=(('eef_pos', 0.2),))"

# PickPlace keeps the first comparison's OSC_POSE setting until it is measured at Lift's.
sb3_hier/PandaPickPlace-v0:
  <<: *default
  env_kwargs: "dict(controller='OSC_POSE')"

sb3_hier/PointMaze_UMaze-v3: &robotics_maze      # gymnasium-robotics: Dict observations
  <<: *default
  policy: MultiInputPolicy
  n_timesteps: !!float 2e5
  learning_starts: 1000

sb3_hier/PointMaze_UMazeDense-v3:
  <<: *robotics_maze

sb3_hier/PointMaze_Medium-v3:
  <<: *robotics_maze

sb3_hier/PointMaze_MediumDense-v3:
  <<: *robotics_maze
  n_timesteps: !!float 3e5
  policy_kwargs: "dict(net_arch=[64, 64])"   # the networks of the measured 300k runs (docs/benchmarks.md)
  manager_kwargs:
    <<: *manager
    gradient_steps: -1          # HIRO's schedule: 90 % det. at 120k/155k/195k on seeds 0-2, 0.92 at 300k, at flat
                                      # SAC's wall time (per env step: 125k/not in 150k/75k at 2-3x the cost per step); benchmarks.md
    her_kwargs: null            # as measured: without HER on the env goal, on by default for GoalEnvs since
  worker_kwargs:
    <<: *worker
    hindsight_fraction: 0.0     # as measured (the GoalEnv default is 0.5; zoo_configs/her/hsac.yml runs both)

sb3_hier/AntMaze_UMaze-v5:
  <<: *robotics_maze
  n_timesteps: !!float 1e6
