# RL Zoo (rl_zoo3 2.9.2) PPO hyperparameters for PlanarBiped-v1 / PlanarBipedHardcore-v1 (and
# their v0 forms, the same entries):
# copied unchanged from rl_zoo3/hyperparams/ppo.yml's BipedalWalker-v3 and
# BipedalWalkerHardcore-v3 entries, renamed to our ids. rl_zoo3 reads one algorithm's file at a
# time (keys are env ids), hence one file per algorithm, as in rl_zoo3/hyperparams/:
#
#   python -m rl_zoo3.train --algo ppo --env PlanarBiped-v1 --gym-packages bipedal_mj \
#       --conf-file benchmarks/rl_zoo_hyperparams/ppo.yml
PlanarBiped-v1: &normal
  normalize: true
  n_envs: 32
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  n_steps: 2048
  batch_size: 64
  gae_lambda: 0.95
  gamma: 0.999
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.18

PlanarBipedHardcore-v1: &hardcore
  normalize: true
  n_envs: 16
  n_timesteps: !!float 10e7
  policy: 'MlpPolicy'
  n_steps: 2048
  batch_size: 64
  gae_lambda: 0.95
  gamma: 0.99
  n_epochs: 10
  ent_coef: 0.001
  learning_rate: lin_2.5e-4
  clip_range: lin_0.2

PlanarBiped-v0: *normal
PlanarBipedHardcore-v0: *hardcore
