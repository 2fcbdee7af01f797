"""Where walkers stop on hardcore courses: each fall, and each episode that ran out of time,
put to the obstacle it happened at.

An evaluation on the native env (``agents.evaluate.run_episodes``) knows each episode's course
(its obstacles: ``bipedal_mj.terrain.obstacles``) and where the hull was when it ended
(``info["x_position"]``). An episode that stopped short of the course's end, by a fall or at the
time limit (stuck), belongs to the obstacle whose boxes' span is nearest the hull's x, if within
``REACH`` of it, else to the grass; an obstacle counts as reached once the hull came within
``REACH`` of its start. A kind's falls and time-outs over its reaches say how often that
obstacle stops the walker: what a curriculum or a learner has to work on.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bipedal_mj.terrain import OBSTACLE_KINDS, Obstacle, Terrain, obstacles

# About the walker's length (its hull is 2.1 wide, a leg 1.1 long): its feet meet a stump while
# the hull is still that far before it, and it tips over that far past a pit's far wall.
REACH = 1.5
GRASS = "grass"


class CourseTally:
    """The obstacles of the course each env row runs, and for each finished episode where it
    stopped and which obstacles it reached."""

    def __init__(self, courses: list[Terrain], episodes: int) -> None:
        self._rows = [obstacles(course) for course in courses]
        self.stopped_at = [""] * episodes
        self.reached: list[list[str]] = [[] for _ in range(episodes)]

    def started(self, rows: np.ndarray, courses: list[Terrain]) -> None:
        """``rows`` began new episodes on ``courses`` (the env's, indexed by row)."""
        for row in rows:
            self._rows[row] = obstacles(courses[row])

    def finished(self, episode: int, row: int, x: float, stopped: bool) -> None:
        """Episode ``episode`` ended on ``row`` with the hull at ``x``, ``stopped`` short of
        the course's end (a fall, the time limit)."""
        course = self._rows[row]
        self.reached[episode] = [o.kind for o in course if o.x_min - REACH <= x]
        if stopped:
            self.stopped_at[episode] = stop_place(course, x)


def stop_place(course: list[Obstacle], x: float) -> str:
    """The kind of the obstacle nearest the hull's ``x`` within ``REACH``, or ``GRASS``."""
    distance, kind = min(
        ((max(o.x_min - x, x - o.x_max, 0.0), o.kind) for o in course), default=(math.inf, GRASS)
    )
    return kind if distance <= REACH else GRASS


def final_x(info: dict[str, Any], row: int) -> float:
    """The hull's x at the end of the episode that ended on ``row`` this step (SAME_STEP
    autoreset puts the new episode's in ``info`` and the finished one's in ``final_info``)."""
    final = info.get("final_info", {})
    source = final if "x_position" in final else info
    return float(np.asarray(source["x_position"])[row])


def obstacle_table(
    stopped_at: list[str], fallen: list[bool], reached: list[list[str]]
) -> dict[str, dict[str, Any]]:
    """Per obstacle kind: times reached, falls and time-outs (``stuck``) at it, and their shares
    of the reaches; for the grass, its falls and time-outs."""
    table: dict[str, dict[str, Any]] = {}
    for kind in (*OBSTACLE_KINDS, GRASS):
        falls = sum(place == kind and fell for place, fell in zip(stopped_at, fallen, strict=True))
        stuck = stopped_at.count(kind) - falls
        table[kind] = {"fell": falls, "stuck": stuck}
        if kind != GRASS:
            times = sum(kinds.count(kind) for kinds in reached)
            table[kind] |= {
                "reached": times,
                "fall_rate": falls / times if times else 0.0,
                "stuck_rate": stuck / times if times else 0.0,
            }
    return table


def format_obstacles(table: dict[str, dict[str, Any]]) -> str:
    """``pit 300 reached, 12 falls (4 %), 3 stuck (1 %); ...``, per kind."""

    def stops(row: dict[str, Any]) -> str:
        if "reached" not in row:
            return f"{row['fell']} falls, {row['stuck']} stuck"
        return (
            f"{row['reached']} reached, {row['fell']} falls ({100 * row['fall_rate']:.0f} %), "
            f"{row['stuck']} stuck ({100 * row['stuck_rate']:.0f} %)"
        )

    return "; ".join(f"{kind} {stops(row)}" for kind, row in table.items())
