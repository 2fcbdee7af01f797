"""BipedalWalker-v3's reward, split into the terms that ``info`` reports."""

from __future__ import annotations

from dataclasses import dataclass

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


def reward_terms(
    weights: RewardWeights,
    x: np.ndarray,
    prev_x: np.ndarray,
    angle: np.ndarray,
    prev_angle: np.ndarray,
    actions: np.ndarray,
    fell: np.ndarray,
) -> dict[str, np.ndarray]:
    """Each walker's reward terms, (n,) each; their sum is the reward.

    As in Box2D, a fall's reward is the fall penalty alone, so the other terms are zero then.
    """
    terms = {
        "reward_forward": weights.forward * (x - prev_x),
        "reward_angle": -weights.angle * (np.abs(angle) - np.abs(prev_angle)),
        # actions are clipped to [-1, 1], as Box2D clips |a| here
        "reward_ctrl": -weights.ctrl * np.abs(actions).sum(axis=-1),
        "reward_fall": np.zeros_like(x),
    }
    if fell.any():
        for key in terms:
            terms[key] = np.where(fell, 0.0, terms[key])
        terms["reward_fall"] = np.where(fell, weights.fall, 0.0)
    return terms
