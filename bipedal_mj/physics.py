"""The walkers' simulation: Box2D-like motors, the terrain window, and the task's readouts.

``BipedPhysics`` holds ``n`` walkers, each on its own course, stepped together from C by
``mujoco.batch`` (bit-identical to stepping each alone, at any thread count). The single env
uses one walker, the vector env many; every readout is an array over the walkers. This module
knows MuJoCo and the model, nothing of observation scaling or rewards. The batch reads the
model when it is made: change a model field afterwards through ``batch.expand(name)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np
from mujoco.batch import MODEL_FIELDS, Batch

from bipedal_mj import kernels
from bipedal_mj.constants import FPS, MOTORS_TORQUE, SPEED_HIP, SPEED_KNEE, TERRAIN_STEP
from bipedal_mj.contacts import LegContacts
from bipedal_mj.domain import DomainWriter
from bipedal_mj.kernels import N_READINGS
from bipedal_mj.lidar import Lidar
from bipedal_mj.model import build_model
from bipedal_mj.options import TaskOptions
from bipedal_mj.start_state import load_start_state
from bipedal_mj.terrain import Terrain
from bipedal_mj.tiles import (
    N_GROUND_TILES,
    N_OBSTACLE_TILES,
    WINDOW_AHEAD,
    WINDOW_BEHIND,
    TileWindow,
    ground_pieces,
    obstacle_pieces,
)

# Motor target speeds, in action order hip 1, knee 1, hip 2, knee 2.
MOTOR_SPEEDS = np.array([SPEED_HIP, SPEED_KNEE, SPEED_HIP, SPEED_KNEE])
_WINDOW = np.array([-WINDOW_BEHIND, WINDOW_AHEAD])
_OBSTACLE_PIECE = 1 << 20  # offsets obstacle piece ids from ground piece ids
# What a snapshot holds: the simulation state that mj_step reads, and the model fields that
# differ per walker.
_STATE_FIELDS = ("time", "qpos", "qvel", "qacc_warmstart", "mocap_pos", "mocap_quat")
_PER_WALKER_FIELDS = ("tendon_frictionloss", "geom_size", "geom_aabb", "geom_rbound")


def substep_timestep(frame_skip: int) -> float:
    """MuJoCo's timestep for ``frame_skip`` substeps a control step (the studies' too)."""
    return 1.0 / (FPS * frame_skip)


class Readings(NamedTuple):
    """The walkers' state in Box2D's frames and signs (angles counter-clockwise), (n,) each."""

    x: np.ndarray  # hull frame origin, Box2D's hull.position
    y: np.ndarray
    angle: np.ndarray  # hull pitch, Box2D's hull.angle
    angular_velocity: np.ndarray
    vx: np.ndarray  # hull centre-of-mass velocity, Box2D's hull.linearVelocity
    vy: np.ndarray
    joint_angles: np.ndarray  # (n, 4): hip 1, knee 1, hip 2, knee 2, as Box2D's joint.angle
    joint_speeds: np.ndarray  # (n, 4)


class StepEvents(NamedTuple):
    """What happened during the substeps of one control step, (n,) each."""

    hull_contact: np.ndarray  # the hull touched the ground at some substep
    diverged: np.ndarray  # the simulation blew up and stopped; its state is meaningless
    any_diverged: bool  # diverged.any(), counted by the kernel that decides it (a numpy
    # reduction cost about 1 us of a single env's step)


class BipedPhysics:
    """``n`` simulated walkers, each on its own course.

    Of ``options`` it reads:

    - ``frame_skip``: MuJoCo steps per control step (timestep = 1 / (FPS * frame_skip)).
    - ``hardcore``: whether to make room for hardcore's obstacles.
    - ``contact_flag``: how a lower leg's ground contact flag is kept. ``"box2d"`` copies
      Box2D's contact listener: the flag turns on when the leg starts touching any terrain piece
      (a landing: at the end of the step it lands in) and off when it stops touching any piece,
      even if it still touches another (so a foot standing across two ground segments can read
      0). ``"touching"`` reads whether the leg touched the ground when the step began.
    - ``toi_landing``: knees that can open and Box2D's landing stop (``bipedal_mj.landing``).
    - ``start``: ``"settled"`` (Box2D's state a step after its reset) or ``"reset"`` (where its
      reset returns, knees apart; with ``toi_landing`` only).
    - ``xml_file``: the walker's MJCF (None: ``envs/planar_biped.xml``).

    Args:
        options: the task's settings, checked when they were made.
        n: number of walkers (>= 1).
        nthread: threads stepping the walkers (0: all cores).
    """

    def __init__(self, options: TaskOptions, n: int = 1, nthread: int = 1) -> None:
        self.options, self.n, self.nthread = options, n, nthread
        frame_skip = options.frame_skip
        n_obstacle_tiles = N_OBSTACLE_TILES if options.hardcore else 0
        path = None if options.xml_file is None else Path(options.xml_file)
        self.model, self.index = build_model(
            N_GROUND_TILES, n_obstacle_tiles, path, open_knees=options.toi_landing
        )
        self.model.opt.timestep = substep_timestep(frame_skip)
        self.batch = Batch(self.model, nsim=n, nthread=nthread)
        b = self.batch
        qpos, qvel = b.bind("qpos"), b.bind("qvel")
        self._qpos_all, self._qvel_all = qpos, qvel
        # The walker's seven coordinates, (n, 7): live views, or with knees that can open (whose
        # slides sit among them) an accessor that reads and writes through to the batch.
        self.qpos = walker_columns(qpos, self.index.walker_qpos)
        self.qvel = walker_columns(qvel, self.index.walker_qvel)
        self._landing = None
        if self.index.open_knees:
            from bipedal_mj import landing

            self._landing = landing
            self._userdata, self._eq_active = b.bind("userdata"), b.bind("eq_active")
            self._userdata_row = landing.userdata_row(self.model)
            self._userdata[:] = self._userdata_row
        # The callback's per-leg state and the knees' equalities are state too, when there.
        self._state_fields = _STATE_FIELDS + (("userdata", "eq_active") if self._landing else ())
        self._rotor_speeds = qvel[:, self.index.rotor_dofs]  # live (n, 4): the target speeds
        self._motor_torque_limits = b.expand("tendon_frictionloss")[:, self.index.motor_tendons]
        # Each walker's motors (Box2D's unless randomized): target speeds and torques at |a| = 1.
        self._motor_speeds = np.tile(MOTOR_SPEEDS, (n, 1))
        self._motor_torques = np.full((n, len(MOTOR_SPEEDS)), MOTORS_TORQUE)
        self._domain = None
        self._per_walker_fields = _PER_WALKER_FIELDS
        if options.domain is not None:
            rows = None
            if self._landing is not None:  # the callback's rows, per walker, at every reset
                rows = np.tile(self._userdata_row, (n, 1))
            self._domain = DomainWriter(
                options.domain, self.model, b, self._motor_speeds, self._motor_torques, rows
            )
            self._per_walker_fields += self._domain.fields
        self._sensordata = b.bind("sensordata")
        self._time = b.bind("time")
        mocap_pos, mocap_quat = b.bind("mocap_pos"), b.bind("mocap_quat")
        size, aabb, rbound = b.expand("geom_size"), b.expand("geom_aabb"), b.expand("geom_rbound")

        def windows(block) -> list[TileWindow]:
            m, g = block.mocap, block.geoms
            return [
                TileWindow(mocap_pos[i, m], mocap_quat[i, m], size[i, g], aabb[i, g], rbound[i, g])
                for i in range(n)
            ]

        self._ground = windows(self.index.ground_tiles)
        self._obstacles = windows(self.index.obstacle_tiles)
        self._lidar = Lidar(n)
        # Where Box2D's reset returns (knees still apart: open knees only), or a step later.
        self._start = load_start_state(at_reset=options.start == "reset")
        hull = self.index.hull_body
        self.hull_origin = self.model.body_pos[hull][[0, 2]].copy()  # where qpos = 0
        self.hull_com = self.model.body_ipos[hull][[0, 2]].copy()  # in the hull frame
        self.terrains: list[Terrain | None] = [None] * n
        n_tiles = self._ground[0].n_tiles + self._obstacles[0].n_tiles
        self._hull_sensor = self.index.hull_contact_sensor
        box2d_flags = options.contact_flag == "box2d"
        self._legs = LegContacts(n, n_tiles, self.index.leg_tile_sensors, box2d_flags)
        self._tile_pieces = np.full((n, n_tiles), -1)  # piece on tile j now
        self._cells = np.full((n, 2), -1)  # the window's ends, in terrain steps
        self._record = {"sensordata": np.zeros((n, frame_skip, self.model.nsensordata))}
        self._all = np.arange(n)
        self._moved, self._ends = np.empty(n, dtype=np.int64), np.empty((n, 2))
        self._walkers: tuple | None = None  # kernels.Walkers, once every walker has a course

    @property
    def frame_skip(self) -> int:
        """MuJoCo steps per control step."""
        return self.options.frame_skip

    # -- episodes ------------------------------------------------------------------------------

    def reset(
        self,
        ids: Sequence[int],
        terrains: Sequence[Terrain],
        pushes: Sequence[float],
        domains: Sequence[dict] | None = None,
    ):
        """Start walkers ``ids`` on ``terrains``, in Box2D's settled state after ``pushes``, on
        the randomized values ``domains`` (``bipedal_mj.domain``; needs the knobs on)."""
        ids = np.asarray(ids, dtype=np.int64)
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        if domains is not None:
            assert self._domain is not None, "randomized values need the knobs that draw them"
            for i, values in zip(ids, domains, strict=True):
                self._domain.write(int(i), values)
        elif self._domain is None:  # Box2D's motors, whatever a restored snapshot had
            self._motor_speeds[ids], self._motor_torques[ids] = MOTOR_SPEEDS, MOTORS_TORQUE
        for i, terrain, push in zip(ids, terrains, pushes, strict=True):
            self.terrains[i] = terrain
            self._ground[i].reset(ground_pieces(terrain))
            self._obstacles[i].reset(obstacle_pieces(terrain))
            self._lidar.reset(i, terrain)
            self.qpos[i], self.qvel[i] = self._start.at(push)  # the rotors start at rest
            if self.options.start == "reset":
                gaps, speeds = self._start.knees_at(push)
                self._qpos_all[i, self.index.knee_gap_qpos] = gaps
                self._qvel_all[i, self.index.knee_gap_qvel] = speeds
        self._cells[ids] = -1
        if self._landing is not None:
            self._userdata[ids] = self._landing_rows(ids)
            self._eq_active[ids] = 1
        self._place_tiles(ids)
        self.batch.forward(ids)
        self._legs.reset(ids, self._sensordata[ids], self._tile_pieces[ids])
        self._renew_walkers()

    def place_walker(self, i: int, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Put walker ``i`` at ``qpos``, ``qvel`` of its seven coordinates (``WALKER_JOINTS``),
        with closed knees at rest where they can open; call ``batch.forward`` after."""
        walker = self.index.rotor_dofs.start  # the rotors follow the walker's dofs
        self._qpos_all[i, :walker], self._qvel_all[i, :walker] = 0.0, 0.0
        self.qpos[i], self.qvel[i] = qpos, qvel
        if self._landing is not None:  # no leg stopped, the knees' equalities on
            self._userdata[i], self._eq_active[i] = self._landing_rows(i), 1

    def _landing_rows(self, ids):
        """The landing callback's userdata a walker starts with: its own, when randomized."""
        return self._userdata_row if self._domain is None else self._domain.landing_rows[ids]

    def step(self, actions: np.ndarray) -> StepEvents:
        """Advance every walker one control step under ``actions``, (n, 4) clipped to [-1, 1]."""
        drive_motors(
            actions, self._rotor_speeds, self._motor_torque_limits,
            self._motor_speeds, self._motor_torques,
        )  # fmt: skip
        self._place_tiles()
        # A walker whose state went bad stops stepping, so its clock stops short of this.
        expected = self._time + (self.frame_skip - 0.5) * self.model.opt.timestep
        if self._landing is None:
            record = self.batch.rollout(self.frame_skip, record=("sensordata",), out=self._record)
        else:  # a new control step: the knees' equalities on again, no leg stopped yet
            self._eq_active[:] = 1
            self._userdata[:, self._landing.SUBSTEP] = 0.0
            with self._landing.installed():
                record = self.batch.rollout(
                    self.frame_skip, record=("sensordata",), out=self._record
                )
            # Outside this rollout (a forward at a reset or restore, a copy stepped by hand)
            # the callback leaves the walkers alone.
            self._userdata[:, self._landing.SUBSTEP] = self._landing.OUTSIDE_STEP
        sensors = record["sensordata"]
        self._legs.update(sensors, self._tile_pieces)
        hull_contact, diverged = np.empty(self.n, dtype=bool), np.empty(self.n, dtype=bool)
        n_diverged = kernels.events(
            sensors, self._hull_sensor, self._time, expected, hull_contact, diverged
        )
        return StepEvents(hull_contact, diverged, n_diverged > 0)

    def _place_tiles(self, ids: np.ndarray | None = None) -> None:
        """Slide the windows of walkers ``ids`` (all when None) to where their hulls are."""
        rows = self._all if ids is None else ids
        moved, ends = self._moved, self._ends
        # Every piece starts and ends on a multiple of TERRAIN_STEP, so the window's pieces
        # change only when one of its ends crosses into another step.
        count = kernels.windows_that_moved(
            self._qpos_all,
            rows,
            self.hull_origin[0],
            _WINDOW,
            TERRAIN_STEP,
            self._cells,
            moved,
            ends,
        )
        for k in range(count):
            i = moved[k]
            lo, hi = ends[k]
            self._ground[i].update(lo, hi)
            self._obstacles[i].update(lo, hi)
            self._tile_pieces[i] = np.concatenate(
                [self._ground[i].placed, self._obstacles[i].placed + _OBSTACLE_PIECE]
            )

    # -- snapshots -----------------------------------------------------------------------------

    def get_state(self) -> dict:
        """Everything that decides the walkers' future, as plain arrays and objects."""
        b = self.batch
        return {
            "state": {f: b.bind(f).copy() for f in self._state_fields},
            "model": {f: b.expand(f).copy() for f in self._per_walker_fields},
            "motors": (self._motor_speeds.copy(), self._motor_torques.copy()),
            "landing_rows": None if self._domain is None else _copy(self._domain.landing_rows),
            "terrains": [None if t is None else t.as_dict() for t in self.terrains],
            "windows": [w.snapshot() for w in self._ground + self._obstacles],
            "contacts": self._legs.get_state(),
            "tiles": (self._tile_pieces.copy(), self._cells.copy()),
        }

    def set_state(self, state: dict) -> None:
        """Restore a ``get_state`` snapshot taken from walkers of the same number and model.

        Raises ``ValueError`` (and changes nothing) for a snapshot whose fields do not have these
        walkers' shapes, such as one saved before the model file gained or lost a degree of
        freedom; it cannot tell a snapshot of the same layout with other parameters.
        """
        b = self.batch
        want = {f: b.expand(f).shape for f in self._per_walker_fields}
        want |= {f: b.bind(f).shape for f in self._state_fields}
        got = {f: np.shape(v) for part in ("model", "state") for f, v in state[part].items()}
        _check_fits("the snapshot", got, want)
        for i, fields in enumerate(state["terrains"]):
            terrain = None if fields is None else Terrain(**fields)
            self.terrains[i] = terrain
            if terrain is not None:
                self._ground[i].reset(ground_pieces(terrain))
                self._obstacles[i].reset(obstacle_pieces(terrain))
                self._lidar.reset(i, terrain)
        for window, snapshot in zip(self._ground + self._obstacles, state["windows"], strict=True):
            window.restore(snapshot)
        for field, value in state["model"].items():
            b.expand(field)[:] = value
        for field, value in state["state"].items():
            b.bind(field)[:] = value
        # A snapshot from before the motors could be randomized has Box2D's.
        nominal = (np.tile(MOTOR_SPEEDS, (self.n, 1)), np.full((self.n, 4), MOTORS_TORQUE))
        self._motor_speeds[:], self._motor_torques[:] = state.get("motors", nominal)
        if self._domain is not None and self._domain.landing_rows is not None:
            rows = state.get("landing_rows")  # a snapshot of a plain walker has none
            self._domain.landing_rows[:] = self._userdata_row if rows is None else rows
        self._legs.set_state(state["contacts"])
        self._tile_pieces, self._cells = (a.copy() for a in state["tiles"])
        b.forward()
        self._renew_walkers()

    # -- pickling and deep copies ---------------------------------------------------------------

    def __getstate__(self) -> dict:
        """What a copy is made from: MuJoCo's batch and the views into it do not pickle, so a
        copy is built anew from the options and takes this state, everything a step reads (the
        batch's whole state rows and every per-walker model field, which ``batch.expand`` edits
        write to, with ``get_state``'s snapshot of the courses, windows and contacts). Edits of
        ``self.model``, which the batch never reads, are not carried."""
        b = self.batch
        expanded = {f: b.expanded(f) for f in sorted(MODEL_FIELDS)}
        return {
            "options": self.options, "n": self.n, "nthread": self.nthread,
            "rows": b.state.copy(),
            "expanded": {f: v.copy() for f, v in expanded.items() if v is not None},
            "snapshot": self.get_state(),
        }  # fmt: skip

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["options"], state["n"], state["nthread"])
        b = self.batch
        targets = {f: b.expand(f) for f in state["expanded"]}
        # Checked before any write: the model file may have changed since the pickling.
        got = {f: v.shape for f, v in state["expanded"].items()} | {"state": state["rows"].shape}
        want = {f: t.shape for f, t in targets.items()} | {"state": b.state.shape}
        _check_fits("the pickled env", got, want)
        for field, values in state["expanded"].items():
            targets[field][:] = values
        b.state[:] = state["rows"]
        self.set_state(state["snapshot"])

    def _renew_walkers(self) -> None:
        """Remake the walkers' arrays for ``kernels.outcomes`` (a reset can replace the lidar's
        course arrays); before every walker has a course there are none."""
        if any(t is None for t in self.terrains):
            self._walkers = None
            return
        self._walkers = kernels.plain(
            kernels.Walkers(
                self._qpos_all, self._qvel_all, self.index.walker_qpos, self.index.walker_qvel,
                self.hull_origin, self.hull_com, self._legs.flags, *self._lidar.course,
            )
        )  # fmt: skip

    # -- readouts ------------------------------------------------------------------------------

    def knee_gaps(self) -> np.ndarray:
        """(n, 2): how far each knee's two anchors are apart (0 where knees cannot open)."""
        if not self.index.open_knees:
            return np.zeros((self.n, 2))
        slides = self._qpos_all[:, self.index.knee_gap_qpos].reshape(self.n, 2, 2)
        return np.hypot(slides[..., 0], slides[..., 1])

    @property
    def leg_contacts(self) -> np.ndarray:
        """(n, 2): each lower leg's ground flag, as Box2D's ``ground_contact`` (live; read only)."""
        return self._legs.flags

    def readings(self, ids=None) -> Readings:
        """The walkers' (all, or ``ids``) state now, in Box2D's frames and signs; copies."""
        rows = self._all if ids is None else np.asarray(ids, dtype=np.int64)
        out = np.empty((len(rows), N_READINGS))
        kernels.read(
            self._qpos_all, self._qvel_all, self.index.walker_qpos, self.index.walker_qvel, rows,
            self.hull_origin, self.hull_com, out,
        )  # fmt: skip
        angles, speeds = kernels.JOINT_ANGLES, kernels.JOINT_SPEEDS
        return Readings(
            *out[:, :angles].T, joint_angles=out[:, angles:speeds], joint_speeds=out[:, speeds:]
        )

    def lidar(self, ids=None) -> np.ndarray:
        """The 10 lidar fractions from each hull's origin, (len(ids), 10)."""
        rows = self._all if ids is None else np.asarray(ids)
        x = self.qpos[rows, 0] + self.hull_origin[0]
        y = self.qpos[rows, 1] + self.hull_origin[1]
        return self._lidar.cast(x, y, rows)

    @property
    def lidar_course(self) -> tuple[np.ndarray, ...]:
        """The courses as the lidar's compiled kernel reads them (``Lidar.course``)."""
        return self._lidar.course

    @property
    def walkers(self) -> tuple:
        """The walkers as ``kernels.outcomes`` reads them (``kernels.Walkers``, live arrays)."""
        assert self._walkers is not None, "reset() every walker before reading them"
        return self._walkers

    def data(self, i: int = 0) -> mujoco.MjData:
        """A copy of walker ``i``'s MjData, to render it or pass it to any MuJoCo function."""
        return self.batch.get_data(i)


class WalkerColumns:
    """Rows of a live (n, k) batch field, at the walker's columns ``columns``: ``a[rows]`` is a
    copy, ``a[rows] = value`` and ``a[rows, j] = value`` write through."""

    def __init__(self, field: np.ndarray, columns: np.ndarray) -> None:
        self.field, self.columns = field, columns
        self.shape = (field.shape[0], len(columns))
        self.ndim, self.dtype = 2, field.dtype

    def copy(self) -> np.ndarray:
        return self.field[:, self.columns].copy()

    def __len__(self) -> int:
        return self.shape[0]

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        return self.field[:, self.columns].astype(dtype or self.field.dtype)

    def _where(self, key) -> tuple[tuple, tuple[int, ...], tuple[int, int]]:
        """numpy's index of ``key`` into the field, the shape ``self[key]`` has, and the
        (rows, columns) block it covers."""
        if isinstance(key, tuple) and len(key) != 2:
            raise IndexError(f"the walker's coordinates take [rows] or [rows, cols], got {key!r}")
        rows, cols = key if isinstance(key, tuple) else (key, slice(None))
        rows, cols = np.arange(self.shape[0])[rows], self.columns[cols]
        if np.ndim(rows) > 1 or np.ndim(cols) > 1:
            raise IndexError("the walker's coordinates take integers, slices or 1-d index arrays")
        shape = np.shape(rows) + np.shape(cols)
        block = (np.size(rows), np.size(cols))
        return np.ix_(np.atleast_1d(rows), np.atleast_1d(cols)), shape, block

    def __getitem__(self, key) -> np.ndarray:
        where, shape, _ = self._where(key)
        return self.field[where].reshape(shape)

    def __setitem__(self, key, value) -> None:
        where, shape, block = self._where(key)
        self.field[where] = np.reshape(np.broadcast_to(value, shape), block)


def walker_columns(field: np.ndarray, columns: np.ndarray) -> np.ndarray | WalkerColumns:
    """``field[:, columns]`` as a live view where the columns run 0, 1, ..., else an accessor."""
    if np.array_equal(columns, np.arange(len(columns))):
        return field[:, : len(columns)]
    return WalkerColumns(field, columns)


def _copy(array: np.ndarray | None) -> np.ndarray | None:
    return None if array is None else array.copy()


def _check_fits(what: str, got: dict[str, tuple], want: dict[str, tuple]) -> None:
    """Refuse state whose fields' shapes are not these walkers' (``got`` against ``want``)."""
    if got != want:
        wrong = sorted(set(got) ^ set(want) | {f for f in got if got[f] != want.get(f)})
        raise ValueError(
            f"{what} does not fit these walkers (fields {', '.join(wrong)} differ): "
            "it was taken from another model of the walker or another number of walkers"
        )


def drive_motors(
    actions: np.ndarray,
    rotor_speeds: np.ndarray,
    torque_limits: np.ndarray,
    speeds: np.ndarray | None = None,
    torques: np.ndarray | None = None,
) -> None:
    """Box2D's motor law, into the rotors' speeds and the motor tendons' torque bounds, (n, 4)
    each: speed ``speeds * sign(a)`` with torque up to ``torques * |a|``, for ``actions`` (n, 4)
    clipped to [-1, 1]. ``speeds`` and ``torques`` are (n, 4) per walker, by default Box2D's
    ``MOTOR_SPEEDS`` and ``MOTORS_TORQUE`` (the studies drive a bare MjData by it too)."""
    n = len(actions)
    speeds = np.tile(MOTOR_SPEEDS, (n, 1)) if speeds is None else speeds
    torques = np.full((n, len(MOTOR_SPEEDS)), MOTORS_TORQUE) if torques is None else torques
    kernels.drive(actions, speeds, torques, rotor_speeds, torque_limits)
