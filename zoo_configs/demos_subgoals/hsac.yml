# HierarchicalSAC with demonstrations and a worker paid only for its sub-goals: the zoo_configs/demos/hsac.yml entry
# (100 noisy expert episodes in both levels' buffers, half of every batch, behaviour cloning at both levels) with the
# worker's env reward removed (env_reward_weight 0), so that it can do the task only through the manager's sub-goals,
# which therefore cover the hand (+-0.2 m) and the fingers (+-0.04 m) per c = 10 steps: without a finger sub-goal
# nothing would pay the worker to grasp. Half of the worker's batch is relabelled with sub-goals it reached
# (hindsight_fraction). LayerNorm critics at both levels: with plain ones the manager's or the worker's critic ran
# away on 1 of 3 seeds. Measured (100k, 3 seeds, docs/benchmarks.md): 72 / 78 / 68 % success (54 / 32 / 0 % with
# plain critics; 82 / 70 / 78 % resumed to 200k), 0 % on every seed with zero, random or frozen sub-goals; below the
# demos entry's 64 / 98 / 98 %, where the worker is also paid the env reward, and flat SAC's 98 / 98 / 100 %.
# Read by `sb3-hier train --algo hsac --config zoo_configs/demos_subgoals/hsac.yml`.
default: &default
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  n_envs: 1
  manager_period: 10
  learning_rate: !!float 1e-3
  batch_size: 256
  buffer_size: 1000000
  ent_coef: auto_0.01
  gamma: 0.98
  tau: 0.05
  learning_starts: 1000
  manager_kwargs: &manager
    learning_rate: !!float 1e-3
    gradient_steps: -1
    ent_coef_learning_rate: !!float 3e-3
    ent_coef_max: 0.1
    target_entropy: 0.0
    batch_size: 128
    buffer_size: 200000
    gamma: 0.95
    tau: 0.05
    sliding_windows: true
  worker_kwargs: &worker
    bootstraps_through_termination: true
    env_reward_weight: 0.0
    hindsight_fraction: 0.5
  policy_kwargs: "dict(net_arch=[256, 256], layer_norm=True)"
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  demonstrations: "dict(episodes=100, action_noise=0.1, demo_fraction=0.5, bc_weight=1.0, bc_q_filter=False, action_margin=0.02)"

sb3_hier/PandaPickPlace-v0:
  <<: *default
  env_kwargs: "dict(controller='OSC_POSITION', horizon=100, goal_blocks=(('eef_pos', 0.2), ('gripper_qpos', 0.04)))"
