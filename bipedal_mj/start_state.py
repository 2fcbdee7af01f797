"""The state Box2D's BipedalWalker-v3 settles into after its reset, as a function of the push.

Fitted by ``scripts/fit_start_state.py`` and stored beside the model in
``box2d_start_state.json``; coordinates are PlanarBiped's qpos and qvel (hull x, z, pitch, then
hip 1, knee 1, hip 2, knee 2).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from bipedal_mj.model import model_path

START_STATE_FILE = model_path().parent / "box2d_start_state.json"


@dataclass(frozen=True)
class StartState:
    qpos0: list[float]
    qpos_per_push: list[float]
    qvel0: list[float]
    qvel_per_push: list[float]
    max_residual: float  # largest error of the linear fit over the fitted seeds
    seeds: int

    def at(self, push: float) -> tuple[np.ndarray, np.ndarray]:
        """(qpos, qvel) Box2D's walker has one step after a reset with horizontal push ``push``."""
        qpos = np.asarray(self.qpos0) + push * np.asarray(self.qpos_per_push)
        qvel = np.asarray(self.qvel0) + push * np.asarray(self.qvel_per_push)
        return qpos, qvel


def load_start_state() -> StartState:
    return StartState(**json.loads(START_STATE_FILE.read_text()))
