"""Registers PlanarBiped-v1 and PlanarBipedHardcore-v1 with Gymnasium, and their v0 forms.

The ids' version history is in ``PlanarBipedEnv``'s docstring. An older id keeps the dynamics
its results came from through its registered keyword arguments, so its walkers and tables stay
reproducible.
"""

from __future__ import annotations

import gymnasium as gym

ENTRY_POINT = "bipedal_mj.env:PlanarBipedEnv"
VECTOR_ENTRY_POINT = "bipedal_mj.vector:PlanarBipedVectorEnv"
LATEST_ID = "PlanarBiped-v1"
LATEST_HARDCORE_ID = "PlanarBipedHardcore-v1"
V0_KWARGS = {"frame_skip": 5}  # v0 stepped the same model in five substeps a control step
# The candidate for v2, Box2D's landing (bipedal_mj.landing), as keywords of the v1 ids: it is
# registered as PlanarBiped-v2 once it meets issue 27's goals, not before, since Gymnasium tells
# every user of an id with a higher version registered to move to it (docs/versions.md).
V2_CANDIDATE_KWARGS = {"toi_landing": True}


def register_envs() -> None:
    """Register the envs; harmless to call more than once."""
    normal = dict(max_episode_steps=1600, reward_threshold=300.0)
    hardcore = dict(max_episode_steps=2000, reward_threshold=300.0)
    specs = {
        LATEST_ID: normal | {"kwargs": {}},
        LATEST_HARDCORE_ID: hardcore | {"kwargs": {"hardcore": True}},
        "PlanarBiped-v0": normal | {"kwargs": dict(V0_KWARGS)},
        "PlanarBipedHardcore-v0": hardcore | {"kwargs": {"hardcore": True, **V0_KWARGS}},
    }
    for env_id, spec in specs.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id, entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT, **spec
            )
