# Issue 28: does the 5-minute candidate solve on 9 of 10 seeds a user picks? The `solve-quick`
# preset (the solve preset with its learning rates annealed over the first 3M of its 6M steps
# to a tenth; its walker the best of 100 validation episodes played every 250k steps) on ten
# fresh seeds, 520-529, chosen on 2026-12-24 before any run and never tuned on; two at a time
# on the 2 cores, one thread each. Each run's walker (best.pt) is then played on the 100 test
# episodes:
#
#   python -m agents sweep sweeps/solve_quick_fresh_seeds.yaml --out runs/sweeps/solve_quick_fresh_seeds
#   python -m tools.seed_table runs/sweeps/solve_quick_fresh_seeds --keep docs/solve/sweeps/solve_quick_fresh_seeds
name: solve_quick_fresh_seeds
base:
  preset: solve-quick
  torch_threads: 1
  env_threads: 1
search:
  seed: {grid: [520, 521, 522, 523, 524, 525, 526, 527, 528, 529]}
resources:
  cpus_per_trial: 1
  max_concurrent: 2
validation:
  episodes: 100
  rank_by: worst
