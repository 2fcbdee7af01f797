"""The 10-ray lidar of BipedalWalker-v3, cast against the terrain tiles only."""

from __future__ import annotations

import mujoco
import numpy as np

from bipedal_mj.constants import LIDAR_RANGE, N_LIDAR

# Ray i leaves the hull at 1.5 * i / 10 rad from straight down toward the front, fixed in the
# world frame: it does not tilt with the hull.
RAY_ANGLES = 1.5 * np.arange(N_LIDAR) / N_LIDAR
RAY_DIRECTIONS = np.stack(
    [np.sin(RAY_ANGLES), np.zeros(N_LIDAR), -np.cos(RAY_ANGLES)], axis=1
)  # (N_LIDAR, 3), unit length


class Lidar:
    """Casts the rays from a point and reports Box2D's fractions (1.0 where nothing is hit)."""

    def __init__(self, terrain_group: int) -> None:
        self._groups = np.zeros(mujoco.mjNGROUP, dtype=np.uint8)
        self._groups[terrain_group] = 1  # the walker's own parts are in another group
        self._vec = RAY_DIRECTIONS.ravel().copy()
        self._geomid = np.zeros(N_LIDAR, dtype=np.int32)
        self._dist = np.zeros(N_LIDAR)
        self._origin = np.zeros(3)

    def cast(self, model: mujoco.MjModel, data: mujoco.MjData, x: float, y: float) -> np.ndarray:
        """Fractions of LIDAR_RANGE to the closest terrain hit from (x, y), shape (N_LIDAR,)."""
        self._origin[0], self._origin[2] = x, y
        mujoco.mj_multiRay(
            model, data, self._origin, self._vec, self._groups, 1, -1,
            self._geomid, self._dist, None, N_LIDAR, LIDAR_RANGE,
        )  # fmt: skip
        # No hit reads -1; a hit past the range (the cutoff only culls whole geoms) reads > 1.
        fraction = self._dist / LIDAR_RANGE
        return np.where(fraction < 0.0, 1.0, np.minimum(fraction, 1.0, out=fraction))
