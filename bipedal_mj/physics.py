"""The walker's simulation: stepping with Box2D-like motors, and the readouts the task needs.

Kept apart from the Gymnasium task (``bipedal_mj.env``): this module knows MuJoCo and the model,
nothing of observations' scaling or rewards.
"""

from __future__ import annotations

from dataclasses import dataclass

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
_WARNINGS = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS,
             mujoco.mjtWarning.mjWARN_BADQVEL)  # fmt: skip


@dataclass
class StepEvents:
    """What happened during the substeps of one control step."""

    hull_contact: bool  # the hull touched the ground at some substep
    diverged: bool  # the simulation blew up (MuJoCo reset it); the state is meaningless


class BipedPhysics:
    """One simulated walker on one course.

    Args:
        frame_skip: MuJoCo steps per control step (timestep = 1 / (FPS * frame_skip)).
        hardcore: whether to make room for hardcore's obstacles.
    """

    def __init__(self, frame_skip: int = 5, hardcore: bool = False) -> None:
        if frame_skip < 1:
            raise ValueError(f"frame_skip must be >= 1, got {frame_skip}")
        self.frame_skip = frame_skip
        self.model, self.index = build_model(N_GROUND_TILES, N_OBSTACLE_TILES if hardcore else 0)
        self.model.opt.timestep = 1.0 / (FPS * frame_skip)
        self.data = mujoco.MjData(self.model)
        idx = self.index
        self._ground = TileWindow(self.model, idx.ground_tile_mocap, idx.ground_tile_geoms)
        self._obstacles = TileWindow(self.model, idx.obstacle_tile_mocap, idx.obstacle_tile_geoms)
        self._lidar = Lidar(idx.terrain_group)
        self._start = load_start_state()
        self._hull_origin = np.array(self.model.body_pos[idx.hull_body])  # where qpos = 0
        self._hull_com = self.model.body_ipos[idx.hull_body][[0, 2]].copy()  # in the hull frame
        self.terrain: Terrain | None = None
        self.leg_contacts = np.zeros(2, dtype=bool)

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
        self.leg_contacts = self._read_leg_contacts()

    def step(self, action: np.ndarray) -> StepEvents:
        """Advance one control step under ``action`` (4 values, already clipped to [-1, 1])."""
        model, data = self.model, self.data
        # Box2D's motor: speed SPEED * sign(a) with torque up to MOTORS_TORQUE * |a|.
        data.ctrl[:] = MOTOR_SPEEDS * np.sign(action)
        torque = MOTORS_TORQUE * np.abs(action)
        model.actuator_forcerange[:, 0] = -torque
        model.actuator_forcerange[:, 1] = torque
        self._place_tiles()
        hull_sensor = self.index.hull_contact_sensor
        hull_contact = False
        for substep in range(self.frame_skip):
            mujoco.mj_step(model, data)
            # Sensors hold the state this substep started from: the first substep's are the
            # contacts at the end of the previous control step, which is what Box2D reports.
            if substep == 0:
                self.leg_contacts = self._read_leg_contacts()
            hull_contact |= data.sensordata[hull_sensor] > 0
        return StepEvents(hull_contact=bool(hull_contact), diverged=self._diverged())

    def _place_tiles(self) -> None:
        x = self.hull_position[0]
        self._ground.update(self.data, x - WINDOW_BEHIND, x + WINDOW_AHEAD)
        self._obstacles.update(self.data, x - WINDOW_BEHIND, x + WINDOW_AHEAD)

    def _read_leg_contacts(self) -> np.ndarray:
        return self.data.sensordata[self.index.leg_contact_sensors] > 0

    def _diverged(self) -> bool:
        warned = any(self.data.warning[w].number > 0 for w in _WARNINGS)
        finite = np.isfinite(self.data.qpos).all() and np.isfinite(self.data.qvel).all()
        return warned or not finite

    # -- readouts, in Box2D's frames and signs -------------------------------------------------

    @property
    def hull_position(self) -> np.ndarray:
        """(x, y) of the hull's frame origin, Box2D's ``hull.position``."""
        return self._hull_origin[[0, 2]] + self.data.qpos[:2]

    @property
    def hull_angle(self) -> float:
        """Counter-clockwise pitch, Box2D's ``hull.angle``."""
        return float(self.data.qpos[2])

    @property
    def hull_angular_velocity(self) -> float:
        return float(self.data.qvel[2])

    @property
    def hull_com_velocity(self) -> np.ndarray:
        """Velocity of the hull's centre of mass, Box2D's ``hull.linearVelocity``."""
        c, s = np.cos(self.data.qpos[2]), np.sin(self.data.qpos[2])
        rx = c * self._hull_com[0] - s * self._hull_com[1]
        ry = s * self._hull_com[0] + c * self._hull_com[1]
        omega = self.data.qvel[2]
        return self.data.qvel[:2] + omega * np.array([-ry, rx])

    @property
    def joint_angles(self) -> np.ndarray:
        """hip 1, knee 1, hip 2, knee 2 as Box2D's ``joint.angle`` reads them."""
        return self.data.qpos[3:7]

    @property
    def joint_speeds(self) -> np.ndarray:
        return self.data.qvel[3:7]

    def lidar(self) -> np.ndarray:
        """The 10 lidar fractions from the hull's origin."""
        x, y = self.hull_position
        return self._lidar.cast(self.model, self.data, np.array([x, 0.0, y]))
