"""BipedalWalker-v3's 10-ray lidar, cast against the course's geometry in numpy.

Box2D casts each ray against the terrain's edge shapes and obstacle polygons and reports the
fraction of LIDAR_RANGE to the closest hit. This does the same, for many walkers at once:
each ray against the ground segments ahead of it and the edges of nearby obstacle boxes. It
needs no MuJoCo geoms, so the physics only holds the ground that the walker can touch.
"""

from __future__ import annotations

import numpy as np

from bipedal_mj.constants import LIDAR_RANGE, N_LIDAR, TERRAIN_STEP
from bipedal_mj.terrain import Terrain

# Ray i leaves the hull at 1.5 * i / 10 rad from straight down toward the front, fixed in the
# world frame: it does not tilt with the hull.
RAY_ANGLES = 1.5 * np.arange(N_LIDAR) / N_LIDAR
RAY_DIRECTIONS = np.stack(
    [np.sin(RAY_ANGLES), np.zeros(N_LIDAR), -np.cos(RAY_ANGLES)], axis=1
)  # (N_LIDAR, 3) in MuJoCo's x-y-z, unit length
_DX, _DY = RAY_DIRECTIONS[:, 0] * LIDAR_RANGE, RAY_DIRECTIONS[:, 2] * LIDAR_RANGE  # ray ends
# Ground segments a ray can reach: from the one under the hull to LIDAR_RANGE ahead.
_N_SEGMENTS = int(np.ceil(LIDAR_RANGE / TERRAIN_STEP)) + 1
_SEGMENT_VERTICES = np.arange(_N_SEGMENTS + 1)
_MAX_BOXES = 8  # obstacle boxes within reach of the rays at once


class Lidar:
    """Lidar fractions for ``n`` walkers, each on its own course (set by ``reset``)."""

    def __init__(self, n: int) -> None:
        self._ground_y: np.ndarray | None = None  # (n, TERRAIN_LENGTH) polyline heights
        self._boxes: list[np.ndarray] = [np.zeros((0, 4))] * n
        self._box_x_max: list[np.ndarray] = [np.zeros(0)] * n
        self._has_boxes = np.zeros(n, dtype=bool)
        self._n = n

    def reset(self, i: int, terrain: Terrain) -> None:
        if self._ground_y is None:
            self._ground_y = np.zeros((self._n, len(terrain.y)))
        self._ground_y[i] = terrain.y
        order = np.argsort(terrain.boxes[:, 0], kind="stable")
        self._boxes[i] = terrain.boxes[order]
        self._box_x_max[i] = self._boxes[i][:, 2]
        self._has_boxes[i] = len(order) > 0

    def cast(self, x: np.ndarray, y: np.ndarray, ids: np.ndarray) -> np.ndarray:
        """Fractions of LIDAR_RANGE to the closest hit from each (x, y), (len(ids), N_LIDAR)."""
        assert self._ground_y is not None, "reset() every walker before casting"
        n_vertices = self._ground_y.shape[1]
        # From the segment under the hull on: the vertices' indices, gathered in one go.
        first = np.minimum(np.maximum((x // TERRAIN_STEP).astype(np.int64), 0), n_vertices - 2)
        vertex = np.minimum(first[:, None] + _SEGMENT_VERTICES, n_vertices - 1)
        vx = vertex * TERRAIN_STEP
        vy = self._ground_y.ravel()[vertex + (np.asarray(ids) * n_vertices)[:, None]]
        ax, ay, bx, by = vx[:, :-1], vy[:, :-1], vx[:, 1:], vy[:, 1:]
        if self._has_boxes[ids].any():
            bax, bay, bbx, bby = self._box_edges(x, y, ids)
            ax, ay = np.concatenate([ax, bax], 1), np.concatenate([ay, bay], 1)
            bx, by = np.concatenate([bx, bbx], 1), np.concatenate([by, bby], 1)
        return _closest_hit(x, y, ax, ay, bx, by)

    def _box_edges(self, x: np.ndarray, y: np.ndarray, ids: np.ndarray):
        """The 4 edges of each walker's obstacle boxes within reach, padded to a fixed count."""
        edges = np.full((len(ids), 4 * _MAX_BOXES, 4), np.nan)  # NaN edges never hit
        for row, (i, xi, yi) in enumerate(zip(ids, x, y, strict=True)):
            first = np.searchsorted(self._box_x_max[i], xi)
            near = self._boxes[i][first:]
            near = near[near[:, 0] <= xi + LIDAR_RANGE]
            # Box2D's polygon ray cast misses a polygon whose inside the ray starts from.
            x0, y0, x1, y1 = near.T
            near = near[~((x0 < xi) & (xi < x1) & (y0 < yi) & (yi < y1))][:_MAX_BOXES]
            edges[row, : 4 * len(near)] = box_edges(near).reshape(-1, 4)
        return edges[..., 0], edges[..., 1], edges[..., 2], edges[..., 3]


def box_edges(boxes: np.ndarray) -> np.ndarray:
    """The 4 edges of each (x_min, y_min, x_max, y_max) box, (n, 4, 4) as (ax, ay, bx, by).

    Counter-clockwise from the bottom left corner, as Box2D's fixtures list their vertices.
    """
    x0, y0, x1, y1 = boxes.T
    return np.stack(
        [
            np.stack([x0, y0, x1, y0], axis=-1),  # bottom
            np.stack([x1, y0, x1, y1], axis=-1),  # right
            np.stack([x1, y1, x0, y1], axis=-1),  # top
            np.stack([x0, y1, x0, y0], axis=-1),  # left
        ],
        axis=1,
    )


def _closest_hit(x, y, ax, ay, bx, by) -> np.ndarray:
    """Fraction along each ray (x, y) -> (x, y) + range * direction to the nearest segment."""
    ex, ey = (bx - ax)[:, None, :], (by - ay)[:, None, :]  # (n, 1, S)
    px, py = (ax - x[:, None])[:, None, :], (ay - y[:, None])[:, None, :]
    dx, dy = _DX[None, :, None], _DY[None, :, None]  # (1, N_LIDAR, 1)
    # Ray (x, y) + t d meets segment a + u e where t = (p x e) / (d x e), u = (p x d) / (d x e).
    denom = dx * ey - dy * ex
    t_num, u_num = px * ey - py * ex, px * dy - py * dx
    # 0 <= t, u <= 1 without dividing: same sign as denom, and no larger than it.
    sign = np.sign(denom)
    t_num, u_num, denom = t_num * sign, u_num * sign, denom * sign
    hit = (t_num >= 0.0) & (t_num <= denom) & (u_num >= 0.0) & (u_num <= denom) & (denom > 0)
    t = np.divide(t_num, denom, out=np.ones_like(denom), where=hit)
    return t.min(axis=-1)
