"""What every report section shares: the two env ids, Box2D's availability, small statistics."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from comparison.trajectories import BOX2D_ID, MUJOCO_ID

ENV_IDS = (BOX2D_ID, MUJOCO_ID)
SHORT = {BOX2D_ID: "Box2D", MUJOCO_ID: "MuJoCo"}
# The heuristic walker's seeds are split: a model or setting is chosen on the first range and
# reported on the second, which nothing was chosen on.
HEURISTIC_CHOICE_SEEDS = range(0, 300)
HEURISTIC_TEST_SEEDS = range(1000, 2000)
BOX2D_MISSING = (
    'Box2D is not installed, so BipedalWalker-v3 cannot be made (pip install -e ".[box2d]")'
)


def seed_range(text: str) -> range:
    """``"lo:hi"`` (a command line's seeds) as ``range(lo, hi)``; argparse reports a bad one."""
    lo, hi = (int(part) for part in text.split(":"))
    if hi <= lo:
        raise ValueError(f"seeds {text!r}: hi must be above lo")
    return range(lo, hi)


def box2d_available() -> bool:
    """Whether Gymnasium's BipedalWalker-v3 can be made here."""
    try:
        import Box2D  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass(frozen=True)
class Spread:
    """Mean, standard deviation, extremes and count of a sample."""

    mean: float
    std: float
    min: float
    max: float
    n: int

    @classmethod
    def of(cls, values: list[float] | np.ndarray) -> Spread:
        v = np.asarray(values, dtype=np.float64)
        if v.size == 0:
            nan = float("nan")
            return cls(nan, nan, nan, nan, 0)
        return cls(float(v.mean()), float(v.std()), float(v.min()), float(v.max()), int(v.size))

    @property
    def sem(self) -> float:
        """Standard error of the mean."""
        return self.std / math.sqrt(self.n) if self.n > 1 else float("nan")

    def fmt(self, digits: int = 1) -> str:
        return f"{self.mean:.{digits}f} ± {self.std:.{digits}f}"


def fmt(value: float, digits: int = 3) -> str:
    """A number for a Markdown table ("n/a" for NaN)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    return f"{value:.{digits}f}"


def md_table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)
