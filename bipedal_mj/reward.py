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
    x: float,
    prev_x: float,
    angle: float,
    prev_angle: float,
    action: np.ndarray,
    fell: bool,
) -> dict[str, float]:
    """The step's reward terms; their sum is the reward.

    As in Box2D, a fall's reward is the fall penalty alone, so the other terms are zero then.
    """
    if fell:
        return {"reward_forward": 0.0, "reward_angle": 0.0, "reward_ctrl": 0.0,
                "reward_fall": weights.fall}  # fmt: skip
    return {
        "reward_forward": weights.forward * (x - prev_x),
        "reward_angle": -weights.angle * (abs(angle) - abs(prev_angle)),
        "reward_ctrl": -weights.ctrl * float(np.abs(action).sum()),  # action is clipped
        "reward_fall": 0.0,
    }
