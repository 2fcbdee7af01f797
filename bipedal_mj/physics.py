"""The walker's simulation: stepping with Box2D-like motors, and the readouts the task needs.

Kept apart from the Gymnasium task (``bipedal_mj.env``): this module knows MuJoCo and the model,
nothing of observations' scaling or rewards. It runs once per control step in every env, so the
hot paths read MuJoCo's arrays once and work on Python floats.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from bipedal_mj.constants import FPS, MOTORS_TORQUE, SPEED_HIP, SPEED_KNEE
from bipedal_mj.lidar import Lidar
from bipedal_mj.model import build_model
from bipedal_mj.start_state import load_start_state
from bipedal_mj.terrain import Terrain
from bipedal_mj.tiles import TileWindow, ground_pieces, obstacle_pieces

# Motor target speeds per actuator, in action order hip 1, knee 1, hip 2, knee 2.
MOTOR_SPEEDS = np.array([SPEED_HIP, SPEED_KNEE, SPEED_HIP, SPEED_KNEE])
# The window of terrain placed around the hull origin: the legs reach about 2.3 behind it and
# the lidar 5.3 ahead.
WINDOW_BEHIND = 3.0
WINDOW_AHEAD = 5.8
N_GROUND_TILES = 22  # covers WINDOW_BEHIND + WINDOW_AHEAD with a segment to spare at each end
N_OBSTACLE_TILES = 10  # a full 4-step stair run plus a pit fit in the window
CONTACT_FLAGS = ("box2d", "touching")
_BADQPOS = int(mujoco.mjtWarning.mjWARN_BADQPOS)
_BADQVEL = int(mujoco.mjtWarning.mjWARN_BADQVEL)
_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)


class Readings(NamedTuple):
    """The walker's state in Box2D's frames and signs (angles counter-clockwise)."""

    x: float  # hull frame origin, Box2D's hull.position
    y: float
    angle: float  # hull pitch, Box2D's hull.angle
    angular_velocity: float
    vx: float  # hull centre-of-mass velocity, Box2D's hull.linearVelocity
    vy: float
    joint_angles: list[float]  # hip 1, knee 1, hip 2, knee 2, as Box2D's joint.angle
    joint_speeds: list[float]


class StepEvents(NamedTuple):
    """What happened during the substeps of one control step."""

    hull_contact: bool  # the hull touched the ground at some substep
    diverged: bool  # the simulation blew up and MuJoCo reset it; the state is meaningless


class BipedPhysics:
    """One simulated walker on one course.

    Args:
        frame_skip: MuJoCo steps per control step (timestep = 1 / (FPS * frame_skip)).
        hardcore: whether to make room for hardcore's obstacles.
        contact_flag: how a lower leg's ground contact flag is kept. ``"box2d"`` copies Box2D's
            contact listener: the flag turns on when the leg starts touching any terrain piece
            and off when it stops touching any piece, even if it still touches another (so a
            foot standing across two ground segments can read 0). ``"touching"`` reads 1 exactly
            while the leg touches the ground.
    """

    def __init__(
        self, frame_skip: int = 5, hardcore: bool = False, contact_flag: str = "box2d"
    ) -> None:
        if frame_skip < 1:
            raise ValueError(f"frame_skip must be >= 1, got {frame_skip}")
        if contact_flag not in CONTACT_FLAGS:
            raise ValueError(f"contact_flag must be one of {CONTACT_FLAGS}, got {contact_flag!r}")
        self.frame_skip = frame_skip
        self.contact_flag = contact_flag
        self.model, self.index = build_model(N_GROUND_TILES, N_OBSTACLE_TILES if hardcore else 0)
        self.model.opt.timestep = 1.0 / (FPS * frame_skip)
        self.data = mujoco.MjData(self.model)
        idx = self.index
        self._ground = TileWindow(
            "ground", self.model, idx.ground_tile_mocap, idx.ground_tile_geoms
        )
        self._obstacles = TileWindow(
            "obstacle", self.model, idx.obstacle_tile_mocap, idx.obstacle_tile_geoms
        )
        self._lidar = Lidar(idx.terrain_group)
        self._start = load_start_state()
        self._hull_origin = self.model.body_pos[idx.hull_body][[0, 2]].tolist()  # at qpos = 0
        self._hull_com = self.model.body_ipos[idx.hull_body][[0, 2]].tolist()  # in hull frame
        # Which window and tile each terrain geom is, to name the piece a leg touches.
        self._tile_of_geom = {
            int(g): (self._ground, t) for t, g in enumerate(idx.ground_tile_geoms)
        }
        self._tile_of_geom.update(
            {int(g): (self._obstacles, t) for t, g in enumerate(idx.obstacle_tile_geoms)}
        )
        # Live views, kept because creating them costs more than the writes they serve.
        self._ctrl = self.data.ctrl
        self._torque_min = self.model.actuator_forcerange[:, 0]
        self._torque_max = self.model.actuator_forcerange[:, 1]
        self._warnings = self.data.warning.number
        self.terrain: Terrain | None = None
        self.leg_contacts = [False, False]
        self._touched: list[set] = [set(), set()]  # terrain pieces each lower leg touches

    # -- episode -------------------------------------------------------------------------------

    def reset(self, terrain: Terrain, push: float) -> None:
        """Start on ``terrain`` in the state Box2D's walker has after a reset with ``push``."""
        mujoco.mj_resetData(self.model, self.data)
        self.terrain = terrain
        self._ground.reset(self.data, ground_pieces(terrain))
        self._obstacles.reset(self.data, obstacle_pieces(terrain))
        qpos, qvel = self._start.at(push)
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        self._place_tiles()
        mujoco.mj_forward(self.model, self.data)
        self._touched = self._touched_pieces()
        self.leg_contacts = [bool(pieces) for pieces in self._touched]

    def step(self, action: np.ndarray) -> StepEvents:
        """Advance one control step under ``action`` (4 values, already clipped to [-1, 1])."""
        model, data = self.model, self.data
        # Box2D's motor: speed SPEED * sign(a) with torque up to MOTORS_TORQUE * |a|.
        np.multiply(MOTOR_SPEEDS, np.sign(action), out=self._ctrl)
        np.multiply(MOTORS_TORQUE, np.abs(action), out=self._torque_max)
        np.negative(self._torque_max, out=self._torque_min)
        self._place_tiles()
        sensordata, hull = data.sensordata, self.index.hull_contact_sensor
        # The sensors and contacts after a substep are those of the state it started from: the
        # first substep's are the contacts at the end of the previous control step, which is
        # what Box2D's contact listener reports.
        mujoco.mj_step(model, data)
        self._update_leg_contacts()
        hull_contact = sensordata[hull] > 0
        for _ in range(self.frame_skip - 1):
            mujoco.mj_step(model, data)
            hull_contact = hull_contact or sensordata[hull] > 0
        # On a bad state MuJoCo counts a warning and resets the data; reset() clears the counts.
        warnings = self._warnings
        diverged = bool(warnings[_BADQPOS] or warnings[_BADQVEL] or warnings[_BADQACC])
        return StepEvents(bool(hull_contact), diverged)

    def _place_tiles(self) -> None:
        x = float(self.data.qpos[0]) + self._hull_origin[0]
        self._ground.update(self.data, x - WINDOW_BEHIND, x + WINDOW_AHEAD)
        if self._obstacles.n_tiles:
            self._obstacles.update(self.data, x - WINDOW_BEHIND, x + WINDOW_AHEAD)

    def _touched_pieces(self) -> list[set]:
        """For each lower leg, the terrain pieces (window, piece index) it touches now."""
        touched: list[set] = [set(), set()]
        if self.data.ncon == 0:
            return touched
        leg_1, leg_2 = self.index.lower_leg_geoms
        for g1, g2 in self.data.contact.geom.tolist():
            if leg_1 in (g1, g2):
                leg, other = 0, g1 + g2 - leg_1
            elif leg_2 in (g1, g2):
                leg, other = 1, g1 + g2 - leg_2
            else:
                continue
            window, tile = self._tile_of_geom[other]
            touched[leg].add((window.kind, window.piece_on(tile)))
        return touched

    def _update_leg_contacts(self) -> None:
        touched = self._touched_pieces()
        for leg, (before, now) in enumerate(zip(self._touched, touched, strict=True)):
            if self.contact_flag == "touching":
                self.leg_contacts[leg] = bool(now)
            elif before - now:
                # Box2D's EndContact clears the flag. A begin in the same step comes first (the
                # newer contact heads Box2D's contact list), so the end wins.
                self.leg_contacts[leg] = False
            elif now - before:
                self.leg_contacts[leg] = True
        self._touched = touched

    # -- readouts ------------------------------------------------------------------------------

    def readings(self) -> Readings:
        """The walker's state now, in Box2D's frames and signs."""
        q, v = self.data.qpos.tolist(), self.data.qvel.tolist()
        angle, omega = q[2], v[2]
        # Box2D's linearVelocity is the centre of mass's: v_com = v_origin + omega x r_com.
        c, s = math.cos(angle), math.sin(angle)
        rx = c * self._hull_com[0] - s * self._hull_com[1]
        ry = s * self._hull_com[0] + c * self._hull_com[1]
        return Readings(
            x=q[0] + self._hull_origin[0],
            y=q[1] + self._hull_origin[1],
            angle=angle,
            angular_velocity=omega,
            vx=v[0] - omega * ry,
            vy=v[1] + omega * rx,
            joint_angles=q[3:7],
            joint_speeds=v[3:7],
        )

    @property
    def hull_position(self) -> tuple[float, float]:
        """(x, y) of the hull's frame origin, Box2D's ``hull.position``."""
        return (
            float(self.data.qpos[0]) + self._hull_origin[0],
            float(self.data.qpos[1]) + self._hull_origin[1],
        )

    def lidar(self) -> np.ndarray:
        """The 10 lidar fractions from the hull's origin."""
        x, y = self.hull_position
        return self._lidar.cast(self.model, self.data, x, y)
