# PPO against PPO+ICM over three seeds each, with the settings the earlier runs pointed to
# (the solve preset's until 2026-12-15, when it went to 6M steps): learning rates annealed to
# 0 (no late collapse), 4M env steps, and
# the curiosity bonus at eta 0.001 (sweeps/icm_eta.yaml: 0.1 -> 273, 0.01 -> 278, 0.001 -> 294 over
# 100 deterministic test episodes at 3M steps).
#
#   python -m agents sweep sweeps/solve_seeds.yaml      # -> sweeps/solve_seeds/
name: solve_seeds
base:
  preset: solve
  anneal_lr: true
  total_steps: 4000000
  icm_variant: forward
  icm_eta: 0.001
search:
  algo: {grid: [ppo, ppo-icm]}
  seed: {grid: [0, 1, 2]}
resources:
  cpus_per_trial: 1
