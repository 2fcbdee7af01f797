# PPO against PPO+ICM (the study's forward-model curiosity, eta 0.1) over 5 seeds each:
# 10 trials of 5M env steps with the study's table.  groups.csv aggregates the seeds
# (mean/std of the best 100-episode average, how many reached 300 and when).
#
#   python -m agents sweep sweeps/ppo_vs_icm.yaml       # -> sweeps/ppo_vs_icm/
name: ppo_vs_icm
base:
  preset: study
  total_steps: 5000000
  icm_variant: forward
search:
  algo: {grid: [ppo, ppo-icm]}
  seed: {grid: [0, 1, 2, 3, 4]}
resources:
  cpus_per_trial: 1
