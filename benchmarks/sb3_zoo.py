"""Stable-Baselines3's PPO with RL Zoo's BipedalWalker-v3 hyperparameters, for comparisons."""

from __future__ import annotations

N_ENVS, N_STEPS = 32, 2048  # RL Zoo: n_envs 32, n_steps 2048 (65536 steps per update)


def zoo_ppo(env_id: str, seed: int = 0):
    """(model, vec_env): SB3 PPO as RL Zoo trains BipedalWalker-v3 (VecNormalize obs+reward)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    import bipedal_mj  # noqa: F401  (registers PlanarBiped-v0)

    venv = VecNormalize(
        make_vec_env(env_id, n_envs=N_ENVS, seed=seed), norm_obs=True, norm_reward=True
    )
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=N_STEPS,
        batch_size=64,
        gae_lambda=0.95,
        gamma=0.999,
        n_epochs=10,
        ent_coef=0.001,
        learning_rate=2.5e-4,
        clip_range=0.18,
        seed=seed,
        verbose=0,
        device="cpu",
    )
    return model, venv
