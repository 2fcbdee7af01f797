"""BipedalWalker-v3's reward, split into the terms that ``info`` reports."""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from bipedal_mj.constants import MOTORS_TORQUE, SCALE

REWARD_TERMS = ("reward_forward", "reward_angle", "reward_ctrl", "reward_fall")


@dataclass(frozen=True)
class RewardWeights:
    """Box2D's weights: shaping = forward * x - angle * |hull angle|, minus a torque cost."""

    forward: float = 130.0 / SCALE  # per unit of x; 300+ over the whole course
    angle: float = 5.0  # per radian of hull tilt
    ctrl: float = 0.00035 * MOTORS_TORQUE  # per unit of |action|, summed over the 4 motors
    fall: float = -100.0  # replaces the step's reward when the walker falls or walks off


def weight_array(weights: RewardWeights) -> np.ndarray:
    """The weights in ``reward_row``'s order: forward, angle, ctrl, fall."""
    return np.array([weights.forward, weights.angle, weights.ctrl, weights.fall])


@numba.njit(cache=True, inline="always")
def reward_row(weights, x, prev_x, angle, prev_angle, action, fell, terms):  # pragma: no cover
    """One walker's reward terms for a step into ``terms``, in ``REWARD_TERMS`` order; their
    sum is the reward. ``action`` must already be clipped to [-1, 1], as Box2D clips |a| for
    the torque cost. As in Box2D, a fall's reward is the fall penalty alone."""
    if fell:
        terms[0], terms[1], terms[2], terms[3] = 0.0, 0.0, 0.0, weights[3]
        return
    effort = 0.0
    for a in action:
        effort += abs(a)
    terms[0] = weights[0] * (x - prev_x)
    terms[1] = -weights[1] * (abs(angle) - abs(prev_angle))
    terms[2] = -weights[2] * effort
    terms[3] = 0.0
