# Issue 28: the 64-env batches over 4M steps, each run keeping its best walker on validation
# episodes (validate_every: 100 deterministic validation episodes every 250k steps), with and
# without reward scaling (normalize_rewards), on the four tuning seeds 100-103 (never the fresh
# seeds of the README's table). A setting is ranked by its worst seed's validation average.
# (The walkers' validation averages are those they were chosen by, so they lean high; the test
# episodes, played only on the fresh seeds, say how high.)
#
#   python -m agents sweep sweeps/robust_validated.yaml --out runs/sweeps/robust_validated
name: robust_validated
base:
  preset: solve
  num_envs: 64
  batch_size: 8192
  minibatch_size: 1024
  total_steps: 4000000
  validate_every: 250000
  torch_threads: 1
  env_threads: 1
search:
  normalize_rewards: {grid: [false, true]}
  seed: {grid: [100, 101, 102, 103]}
resources:
  cpus_per_trial: 1
  max_concurrent: 2
validation:
  episodes: 100
  rank_by: worst
