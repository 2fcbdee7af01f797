"""Box2D's hand-written walking controller, ``BipedalWalkerHeuristics``, as a policy object.

Gymnasium's class keeps its state in class attributes shared by every instance; this wrapper
gives each episode a fresh copy so several can run side by side.
"""

from __future__ import annotations

import numpy as np


class HeuristicWalker:
    """Box2D's state-machine walker; call ``reset()`` at each episode start."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        from gymnasium.envs.box2d.bipedal_walker import BipedalWalkerHeuristics

        self._h = BipedalWalkerHeuristics()
        # Instance copies of the class-level state, so instances don't share it.
        self._h.state = BipedalWalkerHeuristics.STAY_ON_ONE_LEG
        self._h.moving_leg = 0
        self._h.supporting_leg = 1
        self._h.supporting_knee_angle = BipedalWalkerHeuristics.SUPPORT_KNEE_ANGLE
        self._h.a = np.zeros(4)

    @property
    def phase(self) -> str:
        """The gait phase the walker is in: stay_on_one_leg, put_other_down or push_off."""
        h = self._h
        names = {
            h.STAY_ON_ONE_LEG: "stay_on_one_leg",
            h.PUT_OTHER_DOWN: "put_other_down",
            h.PUSH_OFF: "push_off",
        }
        return names[h.state]

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.asarray(self._h.step_heuristic(obs), dtype=np.float32)
