"""Builds the MuJoCo model: the walker from ``planar_biped.xml`` plus the terrain tiles.

The ground is a window of ``n_tiles`` mocap bodies, each one box, that ``bipedal_mj.physics``
slides along the course under the walker. Static world geoms cannot be moved after compiling
(MuJoCo's collision tree keeps their old place), and one body per segment of the whole course
made a step 4x dearer than the window does, so the model never holds more ground than the walker
can touch (the lidar needs no geoms).
"""

from __future__ import annotations

import importlib.resources
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

MODEL_FILE = "planar_biped.xml"
TILE_HALF_DEPTH = 1.0  # y half-size of a tile: wider than the walker, which sits near y = 0
TILE_HALF_THICKNESS = 0.3  # below the surface; thick enough that no foot passes through
TILE_PARKED_HALF_LENGTH = 0.25  # until placed; the physics sizes each tile as it places it
# The walker's degrees of freedom, which begin qpos and qvel (the motors' rotors follow).
WALKER_JOINTS = ("root_x", "root_z", "root_pitch", "hip_1", "knee_1", "hip_2", "knee_2")


def model_path() -> Path:
    """Path of ``planar_biped.xml``: ``envs/`` of a checkout, else the installed package's copy."""
    checkout = Path(__file__).resolve().parent.parent / "envs" / MODEL_FILE
    if checkout.is_file():
        return checkout
    installed = importlib.resources.files("bipedal_mj") / "assets" / MODEL_FILE
    if installed.is_file():
        return Path(str(installed))
    raise FileNotFoundError(
        f"cannot find {MODEL_FILE}: looked for {checkout} and in the installed bipedal_mj package"
    )


def object_id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str, source: str) -> int:
    """The id of ``model``'s object ``name`` of kind ``obj``; a ValueError naming ``source``
    (the model's description) where it has none."""
    found = mujoco.mj_name2id(model, obj, name)
    if found < 0:
        kind = obj.name.removeprefix("mjOBJ_").lower()
        raise ValueError(f"{source} has no {kind} named {name!r}")
    return found


@dataclass(frozen=True)
class TileBlock:
    """A contiguous block of tiles: rows ``mocap`` of mocap_pos, rows ``geoms`` of geom fields."""

    mocap: slice
    geoms: slice


@dataclass(frozen=True)
class ModelIndex:
    """Ids into the compiled model that the physics and renderer read every step."""

    hull_body: int
    ground_tiles: TileBlock
    obstacle_tiles: TileBlock
    hull_contact_sensor: int  # sensordata address
    # sensordata slice of the (2, ground + obstacle tiles) "does lower leg k touch tile j?"
    leg_tile_sensors: slice
    terrain_group: int  # geom group of the tiles
    side_camera: int  # the camera the renderer scrolls along with the hull
    # The motors, in action order: their rotors' qvel entries and their tendons.
    rotor_dofs: slice
    motor_tendons: slice
    # Where WALKER_JOINTS sit in qpos and qvel: 0-6 in a rigid walker; knees that can open
    # (``bipedal_mj.landing``) put their slides among them.
    walker_qpos: np.ndarray
    walker_qvel: np.ndarray
    open_knees: bool = False
    # With open knees, their slides' qpos and qvel entries: knee 1 x, z, knee 2 x, z.
    knee_gap_qpos: np.ndarray | None = None
    knee_gap_qvel: np.ndarray | None = None


def build_model(
    n_ground_tiles: int,
    n_obstacle_tiles: int,
    path: Path | None = None,
    open_knees: bool = False,
) -> tuple[mujoco.MjModel, ModelIndex]:
    """Compile the walker with ``n_ground_tiles`` ground and ``n_obstacle_tiles`` obstacle tiles,
    with knees that can open if ``open_knees`` (``bipedal_mj.landing.open_knees``).

    ``path`` (default ``model_path()``) must keep ``planar_biped.xml``'s names and the layout the
    physics reads (``WALKER_JOINTS`` first in qpos and qvel; the motors in action order); a
    ValueError otherwise says what is missing or out of place, or gives MuJoCo's complaint.
    """
    path = path or model_path()
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as err:
        raise ValueError(f"cannot load the walker's model {path}: {err}") from err
    if open_knees:
        from bipedal_mj import landing  # compiles its callback only when first installed

        try:
            landing.open_knees(spec)
        except (AttributeError, ValueError) as err:  # a model without the lower legs
            raise ValueError(f"cannot open the knees of the walker's model {path}: {err}") from err
    terrain_class = spec.find_default("terrain")
    if terrain_class is None:
        raise ValueError(f'the walker\'s model {path} has no <default class="terrain">')
    tile_size = [TILE_PARKED_HALF_LENGTH, TILE_HALF_DEPTH, TILE_HALF_THICKNESS]
    tiles = [f"ground_tile_{i}" for i in range(n_ground_tiles)]
    tiles += [f"obstacle_tile_{i}" for i in range(n_obstacle_tiles)]
    for name in tiles:
        body = spec.worldbody.add_body(name=name, mocap=True, pos=[0, 0, -50])
        material = "grass" if name.startswith("ground") else "obstacle"
        body.add_geom(name=name, default=terrain_class, size=tile_size, material=material)
    # One "found" contact sensor per (lower leg, tile): which terrain pieces a foot touches,
    # computed in C at every substep, for Box2D's begin/end contact bookkeeping.
    for leg in ("lower_leg_1", "lower_leg_2"):
        for name in tiles:
            spec.add_sensor(
                name=f"{leg}_on_{name}", type=mujoco.mjtSensor.mjSENS_CONTACT,
                objtype=mujoco.mjtObj.mjOBJ_GEOM, objname=leg,
                reftype=mujoco.mjtObj.mjOBJ_GEOM, refname=name,
                intprm=[1, 0, 1],  # data="found", reduce none, num=1
            )  # fmt: skip
    try:
        model = spec.compile()
    except ValueError as err:  # e.g. a sensor's leg geom is not there
        raise ValueError(f"cannot compile the walker's model {path}: {err}") from err

    def obj_id(obj: mujoco.mjtObj, name: str) -> int:
        return object_id(model, obj, name, f"the walker's model {path}")

    def sensor_adr(name: str) -> int:
        return int(model.sensor_adr[obj_id(mujoco.mjtObj.mjOBJ_SENSOR, name)])

    def block(names: list[str]) -> TileBlock:
        if not names:
            return TileBlock(slice(0, 0), slice(0, 0))
        bodies = [obj_id(mujoco.mjtObj.mjOBJ_BODY, n) for n in names]
        mocap = model.body_mocapid[bodies]
        geoms = np.array([obj_id(mujoco.mjtObj.mjOBJ_GEOM, n) for n in names])
        # The physics writes tiles through slices, so each block must be contiguous.
        assert (np.diff(mocap) == 1).all() and (np.diff(geoms) == 1).all()
        return TileBlock(
            slice(int(mocap[0]), int(mocap[-1]) + 1), slice(int(geoms[0]), int(geoms[-1]) + 1)
        )

    adrs = [
        sensor_adr(f"{leg}_on_{name}") for leg in ("lower_leg_1", "lower_leg_2") for name in tiles
    ]
    # Added one after another, so they read as one slice (a view) rather than a gather.
    assert not adrs or np.array_equal(np.diff(adrs), np.ones(len(adrs) - 1))
    leg_sensors = slice(adrs[0], adrs[-1] + 1) if adrs else slice(0, 0)
    # The physics reads the walker as the first entries of qpos and qvel, and the motors through
    # slices (views), so a model file must keep this layout.
    walker = [obj_id(mujoco.mjtObj.mjOBJ_JOINT, j) for j in WALKER_JOINTS]
    walker_qpos, walker_qvel = model.jnt_qposadr[walker].copy(), model.jnt_dofadr[walker].copy()
    in_order = all((np.diff(adr) > 0).all() and adr[0] == 0 for adr in (walker_qpos, walker_qvel))
    first = list(range(len(walker)))
    at_start = list(walker_qpos) == first and list(walker_qvel) == first
    if not in_order or (not open_knees and not at_start):
        raise ValueError(
            f"the walker's model {path} must begin qpos and qvel with the joints "
            f"{', '.join(WALKER_JOINTS)}, in that order"
        )
    motors = ("hip_1", "knee_1", "hip_2", "knee_2")
    rotors = [model.jnt_dofadr[obj_id(mujoco.mjtObj.mjOBJ_JOINT, f"rotor_{m}")] for m in motors]
    tendons = [obj_id(mujoco.mjtObj.mjOBJ_TENDON, f"motor_{m}") for m in motors]
    if not ((np.diff(rotors) == 1).all() and (np.diff(tendons) == 1).all()):
        raise ValueError(
            f"the walker's model {path} must declare the rotor joints and the motor tendons "
            "one after another, in the order hip 1, knee 1, hip 2, knee 2"
        )
    slides = None
    if open_knees:
        slides = [obj_id(mujoco.mjtObj.mjOBJ_JOINT, f"{k}_{a}") for k in ("knee_1", "knee_2")
                  for a in "xz"]  # fmt: skip
    index = ModelIndex(
        hull_body=obj_id(mujoco.mjtObj.mjOBJ_BODY, "hull"),
        ground_tiles=block(tiles[:n_ground_tiles]),
        obstacle_tiles=block(tiles[n_ground_tiles:]),
        hull_contact_sensor=sensor_adr("hull_contact"),
        leg_tile_sensors=leg_sensors,
        terrain_group=int(terrain_class.geom.group),
        side_camera=obj_id(mujoco.mjtObj.mjOBJ_CAMERA, "side"),
        rotor_dofs=slice(int(rotors[0]), int(rotors[-1]) + 1),
        motor_tendons=slice(int(tendons[0]), int(tendons[-1]) + 1),
        walker_qpos=walker_qpos,
        walker_qvel=walker_qvel,
        open_knees=open_knees,
        knee_gap_qpos=None if slides is None else model.jnt_qposadr[slides].copy(),
        knee_gap_qvel=None if slides is None else model.jnt_dofadr[slides].copy(),
    )
    return model, index
