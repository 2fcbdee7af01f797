# Issue 28: does scaling the rewards by the running std of the discounted return (RL Zoo's
# VecNormalize reward, Config.normalize_rewards) make the fast batches solve on every seed?
# 64 envs x 128 steps (the native env is faster at larger N), 4M steps annealed; four tuning
# seeds (100-103, never the fresh seeds of the README's table), each walker scored on 100
# deterministic validation episodes, the setting by its worst seed.
#
#   python -m agents sweep sweeps/robust_reward_norm.yaml --out runs/sweeps/robust_reward_norm
name: robust_reward_norm
base:
  preset: solve
  num_envs: 64
  batch_size: 8192
  minibatch_size: 1024
  total_steps: 4000000
  normalize_rewards: true
  torch_threads: 1
  env_threads: 1
search:
  seed: {grid: [100, 101, 102, 103]}
resources:
  cpus_per_trial: 1
  max_concurrent: 2
validation:
  episodes: 100
  rank_by: worst
