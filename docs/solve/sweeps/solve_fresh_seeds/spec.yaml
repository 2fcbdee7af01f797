# Issue 28: does the recommended preset solve on 9 of 10 seeds a user picks? The `solve`
# preset as it is since 2026-12-20 (6M steps annealed, its walker the best of 100 validation
# episodes played every 250k steps) on ten fresh seeds, 500-509, chosen before any run and
# never tuned on; two at a time on the 2 cores, one thread each. Each run's walker (best.pt)
# is then played on the 100 test episodes (README):
#
#   python -m agents sweep sweeps/solve_fresh_seeds.yaml --out runs/sweeps/solve_fresh_seeds
#   python -m agents evaluate runs/sweeps/solve_fresh_seeds/runs/TRIAL --episodes 100
name: solve_fresh_seeds
base:
  preset: solve
  torch_threads: 1
  env_threads: 1
search:
  seed: {grid: [500, 501, 502, 503, 504, 505, 506, 507, 508, 509]}
resources:
  cpus_per_trial: 1
  max_concurrent: 2
validation:
  episodes: 100
  rank_by: worst
