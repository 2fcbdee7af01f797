"""BipedalWalker-v3's 24-value observation, read off the physics with Box2D's scalings."""

from __future__ import annotations

import numba
import numpy as np
from gymnasium import spaces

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
from bipedal_mj.physics import Readings

OBS_SIZE = 14 + N_LIDAR
LOW = np.array(OBS_LOW, dtype=np.float32)
HIGH = np.array(OBS_HIGH, dtype=np.float32)


def observation_space() -> spaces.Box:
    """One walker's observation space, Box2D's bounds (a new object: spaces hold a generator)."""
    return spaces.Box(LOW, HIGH, dtype=np.float32)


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

_VX, _VY = 0.3 * (VIEWPORT_W / SCALE) / FPS, 0.3 * (VIEWPORT_H / SCALE) / FPS
# Where hip 1, knee 1, hip 2, knee 2 go, and their scalings.
_ANGLE_COLUMNS, _ANGLE_OFFSET = np.array([4, 6, 9, 11]), np.array([0.0, 1.0, 0.0, 1.0])
_SPEED_COLUMNS = np.array([5, 7, 10, 12])
_SPEED_SCALE = np.array([1 / SPEED_HIP, 1 / SPEED_KNEE, 1 / SPEED_HIP, 1 / SPEED_KNEE])
_CONTACT_COLUMNS = np.array([8, 13])


def observe(r: Readings, leg_contacts: np.ndarray, lidar: np.ndarray) -> np.ndarray:
    """Box2D's ``BipedalWalker.step`` observations, (n, 24) float32 for n walkers."""
    obs = np.empty((len(r.x), OBS_SIZE), dtype=np.float32)
    _observe(r.angle, r.angular_velocity, r.vx, r.vy, r.joint_angles, r.joint_speeds,
             leg_contacts, lidar, obs)  # fmt: skip
    return obs


@numba.njit(cache=True)
def _observe(angle, omega, vx, vy, joint_angles, joint_speeds, contacts, lidar, obs):
    for i in range(len(angle)):  # pragma: no cover (compiled)
        observe_row(angle[i], omega[i], vx[i], vy[i], joint_angles[i], joint_speeds[i],
                    contacts[i], lidar[i], obs[i])  # fmt: skip


@numba.njit(cache=True, inline="always")
def observe_row(
    angle, omega, vx, vy, joint_angles, joint_speeds, contacts, lidar, obs
):  # pragma: no cover
    """One walker's observation into ``obs`` (24,) from its readings, flags and lidar."""
    obs[0] = angle
    obs[1] = (2.0 / FPS) * omega
    obs[2] = _VX * vx
    obs[3] = _VY * vy
    for j in range(4):
        obs[_ANGLE_COLUMNS[j]] = joint_angles[j] + _ANGLE_OFFSET[j]
        obs[_SPEED_COLUMNS[j]] = joint_speeds[j] * _SPEED_SCALE[j]
    for leg in range(2):
        obs[_CONTACT_COLUMNS[leg]] = contacts[leg]
    for k in range(N_LIDAR):
        obs[14 + k] = lidar[k]
