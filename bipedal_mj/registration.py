"""Registers PlanarBiped-v0 and PlanarBipedHardcore-v0 with Gymnasium."""

from __future__ import annotations

import gymnasium as gym

ENTRY_POINT = "bipedal_mj.env:PlanarBipedEnv"
VECTOR_ENTRY_POINT = "bipedal_mj.vector:PlanarBipedVectorEnv"


def register_envs() -> None:
    """Register the envs; harmless to call more than once."""
    specs = {
        "PlanarBiped-v0": dict(max_episode_steps=1600, reward_threshold=300.0, kwargs={}),
        "PlanarBipedHardcore-v0": dict(
            max_episode_steps=2000, reward_threshold=300.0, kwargs={"hardcore": True}
        ),
    }
    for env_id, spec in specs.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id, entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT, **spec
            )
