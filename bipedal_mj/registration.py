"""Registers PlanarBiped-v1 and PlanarBipedHardcore-v1 (the default) with Gymnasium, their v0
forms, and v2 (Box2D's landing, ``bipedal_mj.landing``).

The ids' version history is in ``PlanarBipedEnv``'s docstring. An older id keeps the dynamics
its results came from through its registered keyword arguments, so its walkers and tables stay
reproducible. v2 is registered beside v1 but v1 stays the default: v2 predicts Box2D's landings
better and walks Box2D's heuristic walker worse (docs/versions.md).
"""

from __future__ import annotations

import warnings

import gymnasium as gym

ENTRY_POINT = "bipedal_mj.env:PlanarBipedEnv"
VECTOR_ENTRY_POINT = "bipedal_mj.vector:PlanarBipedVectorEnv"
DEFAULT_ID = "PlanarBiped-v1"
DEFAULT_HARDCORE_ID = "PlanarBipedHardcore-v1"
V2_ID = "PlanarBiped-v2"
V2_HARDCORE_ID = "PlanarBipedHardcore-v2"
V0_KWARGS = {"frame_skip": 5}  # v0 stepped the same model in five substeps a control step
V2_KWARGS = {"toi_landing": True}  # v2: the v1 model with Box2D's landing
# Gymnasium tells everyone who makes an id with a higher version registered to move to it; v2
# is not v1's successor (v1 stays the default), so that notice is left out for these ids.
_NOT_OUT_OF_DATE = r".*The environment PlanarBiped(Hardcore)?-v[01] is out of date"


def register_envs() -> None:
    """Register the envs; harmless to call more than once."""
    normal = dict(max_episode_steps=1600, reward_threshold=300.0)
    hardcore = dict(max_episode_steps=2000, reward_threshold=300.0)
    specs = {
        DEFAULT_ID: normal | {"kwargs": {}},
        DEFAULT_HARDCORE_ID: hardcore | {"kwargs": {"hardcore": True}},
        "PlanarBiped-v0": normal | {"kwargs": dict(V0_KWARGS)},
        "PlanarBipedHardcore-v0": hardcore | {"kwargs": {"hardcore": True, **V0_KWARGS}},
        V2_ID: normal | {"kwargs": dict(V2_KWARGS)},
        V2_HARDCORE_ID: hardcore | {"kwargs": {"hardcore": True, **V2_KWARGS}},
    }
    warnings.filterwarnings("ignore", message=_NOT_OUT_OF_DATE, category=DeprecationWarning)
    for env_id, spec in specs.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id, entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT, **spec
            )
