"""A sliding window of mocap boxes that stands in for a course's ground and obstacles.

Every piece of the course (ground segment or obstacle box) has a pose and a size, computed once
per reset. Only the pieces overlapping ``[x - behind, x + ahead]`` around the walker are placed,
piece ``j`` on tile ``j % n_tiles``, so moving the window one piece forward rewrites one tile.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import mujoco
import numpy as np

from bipedal_mj.model import TILE_HALF_DEPTH, TILE_HALF_THICKNESS
from bipedal_mj.terrain import Terrain

PARKED_Z = -50.0  # where an unused tile waits, far below any course


@dataclass(frozen=True)
class Pieces:
    """Boxes of a course, sorted by ``x_min``: poses for mocap, sizes for the geoms."""

    pos: np.ndarray  # (n, 3)
    quat: np.ndarray  # (n, 4)
    size: np.ndarray  # (n, 3) half-sizes
    x_min: np.ndarray  # (n,) x extent, for the window
    x_max: np.ndarray


def ground_pieces(terrain: Terrain) -> Pieces:
    """One box per polyline segment, its top face on the segment."""
    x0, x1 = terrain.x[:-1], terrain.x[1:]
    y0, y1 = terrain.y[:-1], terrain.y[1:]
    dx, dy = x1 - x0, y1 - y0
    length = np.hypot(dx, dy)
    theta = np.arctan2(dy, dx)
    normal = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    centre = np.stack([(x0 + x1) / 2, (y0 + y1) / 2], axis=1) - TILE_HALF_THICKNESS * normal
    n = len(x0)
    pos = np.stack([centre[:, 0], np.zeros(n), centre[:, 1]], axis=1)
    # A counter-clockwise turn in the x-z plane is a turn about -y.
    quat = np.stack([np.cos(theta / 2), np.zeros(n), -np.sin(theta / 2), np.zeros(n)], axis=1)
    size = np.stack([length / 2, np.full(n, TILE_HALF_DEPTH), np.full(n, TILE_HALF_THICKNESS)], 1)
    return Pieces(pos, quat, size, np.minimum(x0, x1), np.maximum(x0, x1))


def obstacle_pieces(terrain: Terrain) -> Pieces:
    """Hardcore's axis-aligned boxes (pit walls, stumps, stair steps) as they are."""
    b = terrain.boxes
    n = len(b)
    pos = np.stack([(b[:, 0] + b[:, 2]) / 2, np.zeros(n), (b[:, 1] + b[:, 3]) / 2], axis=1)
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    size = np.stack([(b[:, 2] - b[:, 0]) / 2, np.full(n, TILE_HALF_DEPTH), (b[:, 3] - b[:, 1]) / 2])
    order = np.argsort(b[:, 0], kind="stable")
    return Pieces(pos[order], quat[order], size.T[order], b[order, 0], b[order, 2])


class TileWindow:
    """Places the pieces near the walker on a fixed set of mocap tiles."""

    def __init__(
        self, kind: str, model: mujoco.MjModel, mocap_ids: np.ndarray, geom_ids: np.ndarray
    ) -> None:
        self.kind = kind  # names the window in contact bookkeeping
        self._model = model
        self._mocap = mocap_ids
        self._geoms = geom_ids
        self.n_tiles = len(mocap_ids)
        self._pieces: Pieces | None = None
        self._placed = np.full(self.n_tiles, -1)  # piece index on each tile
        self._placed_list = self._placed.tolist()  # the same, for scalar look-ups
        self._span = (0, 0)  # pieces [first, last) placed now
        self._x_min: list[float] = []  # the pieces' extents as lists: bisect beats numpy here
        self._x_max: list[float] = []
        # Compile-time sizes and bounds, restored on reset so no episode sees an earlier one's.
        self._fresh = (
            model.geom_size[geom_ids].copy(),
            model.geom_aabb[geom_ids].copy(),
            model.geom_rbound[geom_ids].copy(),
        )

    def piece_on(self, tile: int) -> int:
        """Index of the piece placed on ``tile``, -1 if it is parked."""
        return self._placed_list[tile]

    def reset(self, data: mujoco.MjData, pieces: Pieces) -> None:
        self._pieces = pieces
        self._placed[:] = -1
        self._placed_list = self._placed.tolist()
        self._span = (0, 0)
        self._x_min, self._x_max = pieces.x_min.tolist(), pieces.x_max.tolist()
        data.mocap_pos[self._mocap] = [0.0, 0.0, PARKED_Z]
        data.mocap_quat[self._mocap] = [1.0, 0.0, 0.0, 0.0]
        geoms = self._geoms
        size, aabb, rbound = self._fresh
        self._model.geom_size[geoms], self._model.geom_aabb[geoms] = size, aabb
        self._model.geom_rbound[geoms] = rbound

    def update(self, data: mujoco.MjData, lo: float, hi: float) -> None:
        """Put every piece overlapping ``[lo, hi]`` on its tile; park tiles left empty."""
        p = self._pieces
        if p is None or self.n_tiles == 0:
            return
        first = bisect.bisect_left(self._x_max, lo)
        last = max(first, bisect.bisect_right(self._x_min, hi))
        if (first, last) == self._span:
            return
        self._span = (first, last)
        wanted = np.arange(first, last)
        if len(wanted) > self.n_tiles:
            raise RuntimeError(
                f"{len(wanted)} terrain pieces lie within [{lo:.2f}, {hi:.2f}] but the model has "
                f"only {self.n_tiles} tiles for them"
            )
        target = np.full(self.n_tiles, -1)
        target[wanted % self.n_tiles] = wanted
        changed = target != self._placed
        if not changed.any():
            return
        parked = self._mocap[changed & (target < 0)]
        data.mocap_pos[parked] = [0.0, 0.0, PARKED_Z]
        tiles = np.flatnonzero(changed & (target >= 0))
        pieces = target[tiles]
        data.mocap_pos[self._mocap[tiles]] = p.pos[pieces]
        data.mocap_quat[self._mocap[tiles]] = p.quat[pieces]
        geoms = self._geoms[tiles]
        self._model.geom_size[geoms] = p.size[pieces]
        # MuJoCo's broadphase reads these bounds, computed from the size at compile time.
        self._model.geom_aabb[geoms, 3:] = p.size[pieces]
        self._model.geom_rbound[geoms] = np.linalg.norm(p.size[pieces], axis=1)
        self._placed = target
        self._placed_list = target.tolist()
