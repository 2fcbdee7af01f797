# The seed study's discount-rate finding, redone on PlanarBiped-v0: lowering gamma (to 0.95)
# sped learning up and raised the final score.  PPO with the study's table (preset study),
# gamma from 0.9 to 0.999, 3 seeds each: 18 trials of 5M env steps.
#
#   python -m agents sweep sweeps/gamma.yaml            # -> sweeps/gamma/
#
# At about 4000 env steps/s per trial (one core of a 2-core dev box, first 30k steps of a
# study-preset run) a trial takes 20-25 min, so the 18 trials, 2 at a time, take 3 to 4 hours;
# interrupt it any time and run the same command again to resume.  No early stopping: the
# study compares learning speed over the whole run (uncomment `scheduler` to prune).
name: gamma
base:
  preset: study
  algo: ppo
  total_steps: 5000000
search:
  gamma: {grid: [0.9, 0.95, 0.98, 0.99, 0.995, 0.999]}
  seed: {grid: [0, 1, 2]}
# scheduler: {type: median, grace_period: 1000000}
resources:
  cpus_per_trial: 1     # = torch_threads of the study preset; Ray packs trials onto the CPUs
