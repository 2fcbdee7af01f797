"""BipedalWalker-v3's 24-value observation, read off the physics with Box2D's scalings."""

from __future__ import annotations

import numpy as np

from bipedal_mj.constants import (
    FPS,
    N_LIDAR,
    OBS_HIGH,
    OBS_LOW,
    SCALE,
    SPEED_HIP,
    SPEED_KNEE,
    VIEWPORT_H,
    VIEWPORT_W,
)
from bipedal_mj.physics import BipedPhysics

OBS_SIZE = 14 + N_LIDAR
LOW = np.array(OBS_LOW, dtype=np.float32)
HIGH = np.array(OBS_HIGH, dtype=np.float32)

# What each index means, for docs, reports and tests.
OBS_NAMES = (
    "hull_angle",
    "hull_angular_velocity",
    "vel_x",
    "vel_y",
    "hip_1_angle",
    "hip_1_speed",
    "knee_1_angle",
    "knee_1_speed",
    "leg_1_contact",
    "hip_2_angle",
    "hip_2_speed",
    "knee_2_angle",
    "knee_2_speed",
    "leg_2_contact",
) + tuple(f"lidar_{i}" for i in range(N_LIDAR))

_JOINT_SCALE = np.array([1 / SPEED_HIP, 1 / SPEED_KNEE, 1 / SPEED_HIP, 1 / SPEED_KNEE])


def observe(physics: BipedPhysics, lidar: np.ndarray) -> np.ndarray:
    """The observation of Box2D's ``BipedalWalker.step``, as float32 of shape (24,)."""
    vel = physics.hull_com_velocity
    angles, speeds = physics.joint_angles, physics.joint_speeds * _JOINT_SCALE
    contact = physics.leg_contacts
    return np.array(
        [
            physics.hull_angle,
            2.0 * physics.hull_angular_velocity / FPS,
            0.3 * vel[0] * (VIEWPORT_W / SCALE) / FPS,
            0.3 * vel[1] * (VIEWPORT_H / SCALE) / FPS,
            angles[0],
            speeds[0],
            angles[1] + 1.0,
            speeds[1],
            float(contact[0]),
            angles[2],
            speeds[2],
            angles[3] + 1.0,
            speeds[3],
            float(contact[1]),
            *lidar,
        ],
        dtype=np.float32,
    )
