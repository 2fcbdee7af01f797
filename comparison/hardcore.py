"""Report section 7: hardcore courses (stumps, stairs, pits) held to the normal mode's standard.

- Geometry: every Box2D terrain fixture against ours, vertex for vertex: the ground edges
  against the top faces of our ground tiles, the obstacle polygons against the course's boxes
  and against the collision boxes our obstacle tiles get.
- One step at a time: PlanarBiped-v1 put into Box2D's states along Box2D's heuristic walk on
  hardcore courses plays Box2D's next action; the error where a walker part touches an obstacle
  (a shin against a stump, a foot on a stair, the hull in a pit) beside the error elsewhere.
- The heuristic walker's outcome on both, and the episode end: time limit and course end.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from bipedal_mj.constants import TERRAIN_END_X
from bipedal_mj.model import TILE_HALF_THICKNESS
from bipedal_mj.registration import DEFAULT_HARDCORE_ID
from bipedal_mj.terrain import generate_terrain
from bipedal_mj.tiles import ground_pieces, obstacle_pieces
from comparison.common import BOX2D_ID, Spread, fmt, md_table

HARDCORE_ID = DEFAULT_HARDCORE_ID
BOX2D_HARDCORE_ID = "BipedalWalkerHardcore-v3"  # registered only to point at hardcore=True


@dataclass(frozen=True)
class GeometryGaps:
    """Largest vertex distance between Box2D's fixtures and ours, over ``courses`` courses."""

    courses: int
    edges: int  # ground edge fixtures compared
    polygons: int  # obstacle polygons compared
    ground: float  # edge vertices against our ground tiles' top faces
    boxes: float  # polygon vertices against the course's boxes
    tiles: float  # polygon vertices against our obstacle tiles' collision boxes


def box2d_fixtures(env: gym.Env) -> tuple[np.ndarray, list[np.ndarray]]:
    """Box2D's terrain: ground edges (n, 2, 2) along the course, obstacle polygons (4, 2) each."""
    import Box2D

    edges, polygons = [], []
    for body in env.unwrapped.terrain:
        shape = body.fixtures[0].shape
        vertices = np.array([body.GetWorldPoint(v) for v in shape.vertices], dtype=np.float64)
        (edges if isinstance(shape, Box2D.b2EdgeShape) else polygons).append(vertices)
    edges = np.array(edges)
    return edges[np.argsort(edges[:, 0, 0], kind="stable")], polygons  # Box2D lists them reversed


def _corners(x0, y0, x1, y1) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def _vertex_gap(polygon: np.ndarray, corners: np.ndarray) -> float:
    """Largest distance from each of ``polygon``'s vertices to its nearest corner, and back."""
    d = np.linalg.norm(polygon[:, None, :] - corners[None, :, :], axis=-1)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def geometry_gaps(seeds: list[int]) -> GeometryGaps:
    """Box2D's fixtures against ours on the hardcore courses of ``seeds``."""
    box2d = gym.make(BOX2D_ID, hardcore=True).unwrapped
    ground = boxes = tiles = 0.0
    n_edges = n_polygons = 0
    for seed in seeds:
        box2d.reset(seed=seed)
        edges, polygons = box2d_fixtures(box2d)
        terrain = generate_terrain(gym.utils.seeding.np_random(seed)[0], hardcore=True)
        # The top face of each ground tile, from its pose: centre + half-thickness along the
        # normal, then half the length either way along the segment.
        g = ground_pieces(terrain)
        theta = -2 * np.arctan2(g.quat[:, 2], g.quat[:, 0])  # the turn about -y, back
        tangent = np.stack([np.cos(theta), np.sin(theta)], 1)
        normal = np.stack([-np.sin(theta), np.cos(theta)], 1)
        top = g.pos[:, [0, 2]] + TILE_HALF_THICKNESS * normal
        ends = np.stack([top - g.size[:, :1] * tangent, top + g.size[:, :1] * tangent], 1)
        ground = max(ground, float(np.abs(ends - edges).max()))
        n_edges += len(edges)
        # Obstacles: the same boxes on both, paired one to one in (x_min, y_min) order.
        o = obstacle_pieces(terrain)
        lo, hi = o.pos[:, [0, 2]] - o.size[:, [0, 2]], o.pos[:, [0, 2]] + o.size[:, [0, 2]]
        assert len(polygons) == len(terrain.boxes) == len(o.pos)
        corner = np.array([p.min(0) for p in polygons]).reshape(-1, 2)
        by_corner = np.lexsort((corner[:, 1], corner[:, 0]))
        ours_boxes = terrain.boxes[np.lexsort((terrain.boxes[:, 1], terrain.boxes[:, 0]))]
        ours_tiles = np.lexsort((lo[:, 1], lo[:, 0]))
        for k, (p, t) in enumerate(zip(by_corner, ours_tiles, strict=True)):
            boxes = max(boxes, _vertex_gap(polygons[p], _corners(*ours_boxes[k])))
            tiles = max(tiles, _vertex_gap(polygons[p], _corners(*lo[t], *hi[t])))
        n_polygons += len(polygons)
    box2d.close()
    return GeometryGaps(len(seeds), n_edges, n_polygons, ground, boxes, tiles)


def obstacle_one_step_errors(
    seeds: list[int], steps: int = 600, **env_kwargs: Any
) -> dict[str, dict]:
    """RMS one-step errors per state quantity along Box2D's heuristic walk on hardcore courses,
    split by what Box2D's walker touches over the step: each obstacle contact kind, and none.
    ``env_kwargs`` make another PlanarBiped than the default (``V2_KWARGS``: v2's)."""
    from comparison.model_fit import (
        OBSTACLE_CONTACT,
        STATE_SCALES,
        TransitionResidual,
        record_box2d_runs,
    )

    runs = record_box2d_runs(("heuristic",), seeds, steps, hardcore=True)
    residual = TransitionResidual(runs, horizon=1, stride=1, **env_kwargs)
    errors = residual.errors_in_units()[:, 0]
    # Each window is one step, from state t to t + 1; its contacts are those at either end.
    touching = np.concatenate([r.obstacle_contacts[:-1] | r.obstacle_contacts[1:] for r in runs])
    changes = np.concatenate([np.diff(r.readings, axis=0) for r in runs])
    groups = {
        f"{part} on an obstacle": (touching & bit) > 0 for part, bit in OBSTACLE_CONTACT.items()
    }
    groups["no obstacle contact"] = touching == 0
    rms = lambda a: np.sqrt(np.mean(a**2, axis=0)) if len(a) else np.full(a.shape[1], np.nan)  # noqa: E731
    return {
        name: {"steps": int(mask.sum()), "error": rms(errors[mask]), "change": rms(changes[mask])}
        for name, mask in groups.items()
    } | {"names": list(STATE_SCALES)}


def heuristic_outcomes(seeds: list[int]) -> dict[str, dict[str, Spread]]:
    """Box2D's heuristic walker on the hardcore courses of ``seeds``, on both envs (2000 steps,
    Box2D in a fresh env per seed, as its outcome depends on what its world simulated before)."""
    from comparison.controllers import run_episode

    out = {}
    for label in ("Box2D", "MuJoCo"):
        episodes = []
        for seed in seeds:
            if label == "Box2D":
                env = gym.make(BOX2D_ID, hardcore=True, max_episode_steps=2000)
            else:
                env = gym.make(HARDCORE_ID)
            episodes.append(run_episode(env, "heuristic", seed))
            env.close()
        out[label] = {
            "return": Spread.of([e.ret for e in episodes]),
            "fall": Spread.of([float(e.fallen) for e in episodes]),
            "distance": Spread.of([e.distance for e in episodes]),
        }
    return out


def episode_end() -> dict[str, float]:
    """Time limits and the course end on both (``BipedalWalkerHardcore-v3`` is registered only
    to point at ``hardcore=True``; its spec still holds the limit)."""
    return {
        "box2d_limit": gym.spec(BOX2D_HARDCORE_ID).max_episode_steps,
        "mujoco_limit": gym.spec(HARDCORE_ID).max_episode_steps,
        "course_end": TERRAIN_END_X,
    }


def section(seeds: list[int], one_step_seeds: list[int]) -> tuple[str, dict]:
    """Markdown of section 7 and its findings."""
    geo = geometry_gaps(seeds)
    one = obstacle_one_step_errors(one_step_seeds)
    walk = heuristic_outcomes(seeds)
    end = episode_end()
    names = one.pop("names")
    pick = ["x", "y", "angle", "vx", "vy", "knee_1_speed", "knee_2_speed"]
    rows = []
    for group, r in one.items():
        cells = [
            f"{fmt(r['error'][names.index(q)], 4)} / {fmt(r['change'][names.index(q)], 4)}"
            for q in pick
        ]
        rows.append([group, str(r["steps"]), *cells])
    walk_rows = [
        [what, walk["Box2D"][what].fmt(2), walk["MuJoCo"][what].fmt(2)]
        for what in ("return", "fall", "distance")
    ]
    text = "\n".join(
        [
            f"Geometry, on the hardcore courses of seeds {seeds[0]}-{seeds[-1]} "
            f"({geo.edges} ground edges, {geo.polygons} obstacle polygons): the largest distance "
            f"of a Box2D fixture's vertex from ours is {geo.ground:.1e} for the ground edges "
            f"(our tiles' top faces), {geo.boxes:.1e} for the obstacles (the course's boxes, "
            f"which the lidar casts against) and {geo.tiles:.1e} for the obstacles' collision "
            "boxes (Box2D keeps float32 vertices).",
            "",
            f"One step at a time from Box2D's states along its heuristic walk on hardcore courses "
            f"(seeds {one_step_seeds[0]}-{one_step_seeds[-1]}, up to 600 steps each): RMS "
            "one-step error / RMS of Box2D's own change over the step, by what Box2D's walker "
            "touches at either end of the step.",
            "",
            md_table(["contact", "steps", *pick], rows),
            "",
            f"Box2D's heuristic walker on the hardcore courses of seeds {seeds[0]}-{seeds[-1]} "
            "(2000 steps; Box2D in a fresh env per seed), mean ± std:",
            "",
            md_table(["quantity", "Box2D", "MuJoCo"], walk_rows),
            "",
            f"Episode end: time limit {end['mujoco_limit']} steps (Box2D's "
            f"BipedalWalkerHardcore-v3: {end['box2d_limit']}); the course ends at x = "
            f"{end['course_end']:.2f} on both, as in normal mode.",
        ]
    )
    return text, {"geometry": geo, "one_step": one, "heuristic": walk, "end": end}
