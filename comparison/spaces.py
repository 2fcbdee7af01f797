"""Report section 1: the spaces, and every observation index's meaning and range on both envs."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from bipedal_mj.observation import OBS_NAMES
from comparison.common import ENV_IDS, SHORT, md_table
from comparison.controllers import ControllerResults

# Meaning of each index as Box2D's bipedal_walker.py computes it (PlanarBiped-v1 copies it).
MEANINGS = {
    "hull_angle": "hull angle, rad, counter-clockwise",
    "hull_angular_velocity": "hull angular velocity x 2 / FPS",
    "vel_x": "hull x velocity x 0.3 (600 / 30) / FPS",
    "vel_y": "hull y velocity x 0.3 (400 / 30) / FPS",
    "leg_1_contact": "lower leg 1 touches ground (0/1)",
    "leg_2_contact": "lower leg 2 touches ground (0/1)",
}
for _leg in (1, 2):
    MEANINGS[f"hip_{_leg}_angle"] = f"hip {_leg} joint angle, rad"
    MEANINGS[f"hip_{_leg}_speed"] = f"hip {_leg} joint speed / 4"
    MEANINGS[f"knee_{_leg}_angle"] = f"knee {_leg} joint angle + 1, rad"
    MEANINGS[f"knee_{_leg}_speed"] = f"knee {_leg} joint speed / 6"
for _i in range(10):
    MEANINGS[f"lidar_{_i}"] = f"lidar ray at {1.5 * _i / 10:.2f} rad from down, fraction"


@dataclass(frozen=True)
class IndexStats:
    """One observation index on one env."""

    min: float
    max: float
    mean: float
    std: float


def observation_stats(results: ControllerResults, env_id: str) -> list[IndexStats]:
    """Per-index stats over every observation of every controller's episodes on ``env_id``."""
    obs = np.concatenate(
        [e.observations for (c, eid), eps in results.episodes.items() if eid == env_id for e in eps]
    ).astype(np.float64)
    return [
        IndexStats(float(o.min()), float(o.max()), float(o.mean()), float(o.std())) for o in obs.T
    ]


def index_agrees(b: IndexStats, m: IndexStats) -> bool:
    """Same sign and scale: the [min, max] ranges overlap over at least half their union, and
    the standard deviations are within a factor of two. (Means depend on the gait each walker
    falls into, so they are shown, not tested.)"""
    union = max(b.max, m.max) - min(b.min, m.min)
    overlap = min(b.max, m.max) - max(b.min, m.min)
    range_ok = union < 1e-6 or overlap >= 0.5 * union
    spread = max(b.std, m.std)
    scale_ok = (min(b.std, m.std) + 0.01) / (spread + 0.01) >= 0.5
    return bool(range_ok and scale_ok)


def same_state_gaps(seeds: list[int]) -> np.ndarray:
    """Per index, the largest |Box2D - MuJoCo| observation difference in the same state (the
    common start of each seed, see ``trajectories.aligned_start``): same meaning means ~0."""
    from comparison.trajectories import aligned_start

    envs = [gym.make(e) for e in ENV_IDS]
    gaps = np.zeros(len(OBS_NAMES))
    for seed in seeds:
        b, m = (aligned_start(env, seed).astype(np.float64) for env in envs)
        gaps = np.maximum(gaps, np.abs(b - m))
    for env in envs:
        env.close()
    return gaps


def spaces_table(envs: dict[str, gym.Env]) -> str:
    """Shape, dtype and bounds of both envs' spaces."""
    rows = []
    for env_id, env in envs.items():
        for kind, space in (("observation", env.observation_space), ("action", env.action_space)):
            rows.append(
                [
                    SHORT[env_id],
                    kind,
                    type(space).__name__ + str(space.shape),
                    str(space.dtype),
                    np.array2string(space.low, precision=2, max_line_width=400),
                    np.array2string(space.high, precision=2, max_line_width=400),
                ]
            )
    return md_table(["env", "space", "type", "dtype", "low", "high"], rows)


def spaces_identical(envs: dict[str, gym.Env]) -> bool:
    """Whether both envs declare the same spaces."""
    a, b = (envs[e] for e in ENV_IDS)
    return a.observation_space == b.observation_space and a.action_space == b.action_space


def section(results: ControllerResults) -> tuple[str, dict]:
    """Markdown of section 1, and its findings (identical spaces, indices that agree)."""
    envs = {env_id: gym.make(env_id) for env_id in ENV_IDS}
    identical = spaces_identical(envs)
    table = spaces_table(envs)
    for env in envs.values():
        env.close()
    stats = {env_id: observation_stats(results, env_id) for env_id in ENV_IDS}
    same = same_state_gaps(results.seeds)
    rows, agree = [], []
    for i, name in enumerate(OBS_NAMES):
        b, m = stats[ENV_IDS[0]][i], stats[ENV_IDS[1]][i]
        ok = index_agrees(b, m)
        agree.append(ok)
        rows.append(
            [
                str(i),
                MEANINGS[name],
                f"{b.min:.2f} / {m.min:.2f}",
                f"{b.max:.2f} / {m.max:.2f}",
                f"{b.mean:.3f} / {m.mean:.3f}",
                f"{b.std:.3f} / {m.std:.3f}",
                f"{same[i]:.1e}",
                "yes" if ok else "**no**",
            ]
        )
    n_obs = sum(len(e.observations) for (c, eid), eps in results.episodes.items() for e in eps)
    text = "\n".join(
        [
            "Declared spaces " + ("are identical:" if identical else "**differ**:"),
            "",
            table,
            "",
            f"Every observation seen under the zero, random and heuristic controllers of section "
            f"2 ({n_obs} observations over both envs), per index, Box2D / MuJoCo. *Same state* "
            "= the largest difference of the two observations in the same physical state (the "
            "common start of each seed): ~0 means the same meaning, sign and scale. *Agree* = "
            "the seen [min, max] ranges overlap over at least half their union and the "
            "standard deviations are within a factor of two (means depend on the gait each "
            "walker falls into, so they are shown, not tested).",
            "",
            md_table(
                ["index", "meaning", "min", "max", "mean", "std", "same state", "agree"], rows
            ),
        ]
    )
    return text, {"identical": identical, "agree": agree, "stats": stats, "same_state": same}
