"""The states Box2D's BipedalWalker-v3 starts from, as functions of the push.

Tabulated by ``tools/fit_start_state.py`` and stored beside the model: ``box2d_start_state.json``
has the state one step after Box2D's reset returns, where its legs have settled onto the hull
(PlanarBiped-v0 and v1 start there); ``box2d_reset_state.json`` the state its reset returns,
knees still apart, with their gaps as PlanarBiped-v2's knee slides read them (v2 starts there).
Coordinates are PlanarBiped's qpos and qvel (hull x, z, pitch, then hip 1, knee 1, hip 2, knee 2).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from bipedal_mj.constants import INITIAL_RANDOM
from bipedal_mj.model import model_path

START_STATE_FILE = model_path().parent / "box2d_start_state.json"
RESET_STATE_FILE = model_path().parent / "box2d_reset_state.json"


@dataclass(frozen=True)
class StartState:
    """Box2D's settled state at each of many pushes, sorted by push."""

    push: np.ndarray  # (k,)
    qpos: np.ndarray  # (k, 7)
    qvel: np.ndarray  # (k, 7)
    knee_gaps: np.ndarray | None = None  # (k, 4): knee 1 x, z, knee 2 x, z (the reset table)
    knee_gap_speeds: np.ndarray | None = None  # (k, 4)

    def at(self, push: float) -> tuple[np.ndarray, np.ndarray]:
        """(qpos, qvel) of Box2D's walker at this table's moment after a reset with horizontal
        push ``push``."""
        return self._interpolate(self.qpos, push), self._interpolate(self.qvel, push)

    def knees_at(self, push: float) -> tuple[np.ndarray, np.ndarray]:
        """(gaps, their speeds) of the knees at this moment, (4,) each."""
        assert self.knee_gaps is not None and self.knee_gap_speeds is not None
        gaps, speeds = self.knee_gaps, self.knee_gap_speeds
        return self._interpolate(gaps, push), self._interpolate(speeds, push)

    def _interpolate(self, table: np.ndarray, push: float) -> np.ndarray:
        inside = min(max(push, -INITIAL_RANDOM), INITIAL_RANDOM)
        state = np.array([np.interp(inside, self.push, col) for col in table.T])
        if push != inside:
            # Pushes beyond Box2D's (only domain randomization draws them) go on along the
            # table's least-squares line: an extrapolation, not a state Box2D was seen in.
            slope = np.polyfit(self.push, table, 1)[0]
            state += slope * (push - inside)
        return state


def load_start_state(at_reset: bool = False) -> StartState:
    """The table PlanarBiped-v0/v1 start from, or with ``at_reset`` the one v2 starts from."""
    table = json.loads((RESET_STATE_FILE if at_reset else START_STATE_FILE).read_text())
    keys = ("push", "qpos", "qvel") + (("knee_gaps", "knee_gap_speeds") if at_reset else ())
    return StartState(*(np.asarray(table[key], dtype=np.float64) for key in keys))
