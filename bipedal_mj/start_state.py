"""The state Box2D's BipedalWalker-v3 settles into after its reset, as a function of the push.

Tabulated by ``scripts/fit_start_state.py`` and stored beside the model in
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
    """Box2D's settled state at each of many pushes, sorted by push."""

    push: list[float]
    qpos: list[list[float]]
    qvel: list[list[float]]

    def at(self, push: float) -> tuple[np.ndarray, np.ndarray]:
        """(qpos, qvel) Box2D's walker has one step after a reset with horizontal push ``push``."""
        pushes = np.asarray(self.push)
        qpos = np.array([np.interp(push, pushes, col) for col in np.asarray(self.qpos).T])
        qvel = np.array([np.interp(push, pushes, col) for col in np.asarray(self.qvel).T])
        return qpos, qvel


def load_start_state() -> StartState:
    return StartState(**json.loads(START_STATE_FILE.read_text()))
