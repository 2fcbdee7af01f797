"""Aligned open-loop trajectories of both walkers, in the same physical units.

PlanarBiped-v1 starts in the state Box2D's walker reaches after ``reset()`` and one
``step(zeros)`` (Box2D snaps the legs onto the hull in that first step), so the Box2D side is
stepped once with zeros after its reset and both then get the same actions. Every quantity is
read from the observation (same meaning and scale on both) except the hull's position, read
from Box2D's ``hull.position`` and from MuJoCo's ``data.xpos`` of the hull body (the same point,
the polygon origin).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import mujoco
import numpy as np

from bipedal_mj.constants import (
    FPS,
    INIT_X,
    INIT_Y,
    SCALE,
    SPEED_HIP,
    SPEED_KNEE,
    VIEWPORT_H,
    VIEWPORT_W,
)
from bipedal_mj.registration import DEFAULT_ID

BOX2D_ID = "BipedalWalker-v3"
MUJOCO_ID = DEFAULT_ID

# Physical signals recorded after every step, and how each comes out of the observation.
SIGNALS = (
    "hull_angle",
    "hull_angular_velocity",
    "x_velocity",
    "y_velocity",
    "hull_x",
    "hull_height",
    "hip_1_angle",
    "knee_1_angle",
    "hip_2_angle",
    "knee_2_angle",
    "hip_1_speed",
    "knee_1_speed",
    "hip_2_speed",
    "knee_2_speed",
    "leg_1_contact",
    "leg_2_contact",
)
UNITS = {
    "hull_angle": "rad",
    "hull_angular_velocity": "rad/s",
    "x_velocity": "m/s",
    "y_velocity": "m/s",
    "hull_x": "m",
    "hull_height": "m",
    **{f"{j}_angle": "rad" for j in ("hip_1", "knee_1", "hip_2", "knee_2")},
    **{f"{j}_speed": "rad/s" for j in ("hip_1", "knee_1", "hip_2", "knee_2")},
    "leg_1_contact": "",
    "leg_2_contact": "",
}
_VX = 0.3 * (VIEWPORT_W / SCALE) / FPS
_VY = 0.3 * (VIEWPORT_H / SCALE) / FPS


@dataclass
class Trajectory:
    """``signals[name]`` is a (steps + 1,) array; row 0 is the common start."""

    env_id: str
    seed: int
    signals: dict[str, np.ndarray]
    terminated_at: int | None  # step at which the episode ended (a fall), None if it did not

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signals[name]


def _from_obs(obs: np.ndarray, x: float, y: float) -> list[float]:
    o = np.asarray(obs, dtype=np.float64)
    return [
        o[0],
        o[1] * FPS / 2.0,
        o[2] / _VX,
        o[3] / _VY,
        x,
        y,
        o[4],
        o[6] - 1.0,
        o[9],
        o[11] - 1.0,
        o[5] * SPEED_HIP,
        o[7] * SPEED_KNEE,
        o[10] * SPEED_HIP,
        o[12] * SPEED_KNEE,
        o[8],
        o[13],
    ]


# Box2D's hull polygon centroid in the hull frame: its linearVelocity is this point's.
HULL_COM = np.array([-0.020036, -0.005647])


def box2d_state(env: gym.Env) -> tuple[np.ndarray, np.ndarray]:
    """(qpos, qvel) of PlanarBiped's walker coordinates that reproduce Box2D's walker now."""
    u = env.unwrapped
    hull = u.hull
    angle, omega = hull.angle, hull.angularVelocity
    c, s = np.cos(angle), np.sin(angle)
    r = np.array([c * HULL_COM[0] - s * HULL_COM[1], s * HULL_COM[0] + c * HULL_COM[1]])
    v_origin = np.array(hull.linearVelocity) - omega * np.array([-r[1], r[0]])  # v_com - w x r
    qpos = [hull.position[0] - INIT_X, hull.position[1] - INIT_Y, angle]
    qvel = [v_origin[0], v_origin[1], omega]
    qpos += [j.angle for j in u.joints]
    qvel += [j.speed for j in u.joints]
    return np.array(qpos), np.array(qvel)


def box2d_knee_gaps(env: gym.Env) -> tuple[np.ndarray, np.ndarray]:
    """(positions, velocities), (4,) each: how far each knee joint of Box2D's walker is apart
    now, as PlanarBiped-v2's knee slides (x, z of knee 1, then of knee 2) read it: the lower
    leg's anchor minus the upper leg's, in the lower leg's frame (``bipedal_mj.landing``)."""
    u = env.unwrapped
    positions, velocities = [], []
    for joint in u.joints[1::2]:
        upper, lower = joint.bodyA, joint.bodyB
        a, b = np.array(joint.anchorA), np.array(joint.anchorB)
        c, s = np.cos(lower.angle), np.sin(lower.angle)
        to_leg = np.array([[c, s], [-s, c]])  # world to the lower leg's frame
        gap = b - a
        # d/dt of R s = gap gives R ds/dt = (v_b - v_a) - omega x gap.
        relative = np.array(lower.GetLinearVelocityFromWorldPoint(tuple(b))) - np.array(
            upper.GetLinearVelocityFromWorldPoint(tuple(a))
        )
        omega = lower.angularVelocity
        positions += list(to_leg @ gap)
        velocities += list(to_leg @ (relative - omega * np.array([-gap[1], gap[0]])))
    return np.array(positions), np.array(velocities)


# The order of a readings row, in Box2D's frames (x, y = hull origin; vx, vy = centre of mass).
STATE_NAMES = (
    "x",
    "y",
    "angle",
    "angular_velocity",
    "vx",
    "vy",
    *(f"{j}_angle" for j in ("hip_1", "knee_1", "hip_2", "knee_2")),
    *(f"{j}_speed" for j in ("hip_1", "knee_1", "hip_2", "knee_2")),
)


def box2d_readings(env: gym.Env) -> np.ndarray:
    """Box2D's walker now, as one (14,) row in ``STATE_NAMES`` order."""
    u = env.unwrapped
    hull = u.hull
    head = [*hull.position, hull.angle, hull.angularVelocity, *hull.linearVelocity]
    return np.array(head + [j.angle for j in u.joints] + [j.speed for j in u.joints])


def mujoco_readings(physics, walker: int = 0) -> np.ndarray:
    """A ``BipedPhysics`` walker now, as one (14,) row in ``STATE_NAMES`` order."""
    r = physics.readings([walker])
    head = [r.x[0], r.y[0], r.angle[0], r.angular_velocity[0], r.vx[0], r.vy[0]]
    return np.concatenate([head, r.joint_angles[0], r.joint_speeds[0]])


def box2d_position(env: gym.Env) -> tuple[float, float]:
    """Box2D's hull.position."""
    p = env.unwrapped.hull.position
    return float(p[0]), float(p[1])


def mujoco_position(env: gym.Env) -> tuple[float, float]:
    """The hull body's frame origin in MuJoCo (x forward, z up)."""
    physics = env.unwrapped.physics
    hull = mujoco.mj_name2id(physics.model, mujoco.mjtObj.mjOBJ_BODY, "hull")
    if callable(physics.data):  # the batched physics hands out a copy of the state only
        data = physics.data()
        mujoco.mj_kinematics(physics.model, data)
    else:
        data = physics.data
    p = data.xpos[hull]
    return float(p[0]), float(p[2])


def aligned_start(env: gym.Env, seed: int) -> np.ndarray:
    """Reset ``env`` to the common start state for ``seed``; returns that observation."""
    obs, _ = env.reset(seed=seed)
    if env.spec is not None and env.spec.id == BOX2D_ID:
        obs, *_ = env.step(np.zeros(4, dtype=np.float32))
    return obs


def record(env: gym.Env, seed: int, actions: np.ndarray, stop_on_end: bool = True) -> Trajectory:
    """Play ``actions`` open loop from the aligned start; NaN after the episode ends."""
    is_box2d = env.spec is not None and env.spec.id == BOX2D_ID
    position: Callable[[gym.Env], tuple[float, float]] = (
        box2d_position if is_box2d else mujoco_position
    )
    obs = aligned_start(env, seed)
    rows = np.full((len(actions) + 1, len(SIGNALS)), np.nan)
    rows[0] = _from_obs(obs, *position(env))
    end = None
    for t, a in enumerate(actions):
        obs, _, terminated, truncated, _ = env.step(a)
        rows[t + 1] = _from_obs(obs, *position(env))
        if (terminated or truncated) and stop_on_end:
            end = t + 1
            break
    signals = {name: rows[:, i] for i, name in enumerate(SIGNALS)}
    return Trajectory(env.spec.id if env.spec else "?", seed, signals, end)


def rms_gap(a: Trajectory, b: Trajectory, name: str, steps: int) -> float:
    """Root-mean-square difference of one signal over steps 1..steps (both still running)."""
    x, y = a[name][1 : steps + 1], b[name][1 : steps + 1]
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return float("nan")
    return float(np.sqrt(np.mean((x[ok] - y[ok]) ** 2)))
