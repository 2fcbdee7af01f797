"""Builds the MuJoCo model: the walker from ``planar_biped.xml`` plus the terrain tiles.

The ground is a window of ``n_tiles`` mocap bodies, each one box, that ``bipedal_mj.physics``
slides along the course under the walker. Static world geoms cannot be moved after compiling
(MuJoCo's collision tree keeps their old place), and one body per segment of the whole course
made a step 4x dearer than the window does, so the model never holds more ground than the walker
can touch or its lidar can see.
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


@dataclass(frozen=True)
class ModelIndex:
    """Ids into the compiled model that the physics and renderer read every step."""

    hull_body: int
    hull_geom: int
    ground_tile_bodies: np.ndarray  # (n_ground_tiles,) body ids
    ground_tile_geoms: np.ndarray
    ground_tile_mocap: np.ndarray  # mocap ids, rows of data.mocap_pos
    obstacle_tile_bodies: np.ndarray
    obstacle_tile_geoms: np.ndarray
    obstacle_tile_mocap: np.ndarray
    hull_contact_sensor: int  # sensordata address
    lower_leg_geoms: tuple[int, int]  # lower legs 1 and 2
    terrain_group: int  # geom group the lidar sees


def build_model(
    n_ground_tiles: int, n_obstacle_tiles: int, path: Path | None = None
) -> tuple[mujoco.MjModel, ModelIndex]:
    """Compile the walker with ``n_ground_tiles`` ground and ``n_obstacle_tiles`` obstacle tiles."""
    spec = mujoco.MjSpec.from_file(str(path or model_path()))
    terrain_class = spec.find_default("terrain")
    tile_size = [TILE_PARKED_HALF_LENGTH, TILE_HALF_DEPTH, TILE_HALF_THICKNESS]
    for kind, count, material in (
        ("ground", n_ground_tiles, "grass"),
        ("obstacle", n_obstacle_tiles, "obstacle"),
    ):
        for i in range(count):
            body = spec.worldbody.add_body(name=f"{kind}_tile_{i}", mocap=True, pos=[0, 0, -50])
            body.add_geom(
                name=f"{kind}_tile_{i}", default=terrain_class, size=tile_size, material=material
            )
    model = spec.compile()

    def ids(kind: str, count: int, obj: mujoco.mjtObj) -> np.ndarray:
        names = [f"{kind}_tile_{i}" for i in range(count)]
        return np.array([mujoco.mj_name2id(model, obj, n) for n in names], dtype=np.int64)

    def sensor_adr(name: str) -> int:
        return int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)])

    ground_bodies = ids("ground", n_ground_tiles, mujoco.mjtObj.mjOBJ_BODY)
    obstacle_bodies = ids("obstacle", n_obstacle_tiles, mujoco.mjtObj.mjOBJ_BODY)
    index = ModelIndex(
        hull_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "hull"),
        hull_geom=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "hull"),
        ground_tile_bodies=ground_bodies,
        ground_tile_geoms=ids("ground", n_ground_tiles, mujoco.mjtObj.mjOBJ_GEOM),
        ground_tile_mocap=model.body_mocapid[ground_bodies].copy(),
        obstacle_tile_bodies=obstacle_bodies,
        obstacle_tile_geoms=ids("obstacle", n_obstacle_tiles, mujoco.mjtObj.mjOBJ_GEOM),
        obstacle_tile_mocap=model.body_mocapid[obstacle_bodies].copy(),
        hull_contact_sensor=sensor_adr("hull_contact"),
        lower_leg_geoms=(
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "lower_leg_1"),
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "lower_leg_2"),
        ),
        terrain_group=int(terrain_class.geom.group),
    )
    return model, index
