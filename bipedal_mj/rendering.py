"""Side-view frames from MuJoCo's offscreen renderer, scrolling with the hull like Box2D's view."""

from __future__ import annotations

import mujoco
import numpy as np

from bipedal_mj.constants import LIDAR_RANGE, SCALE, TERRAIN_STEP, VIEWPORT_H, VIEWPORT_W
from bipedal_mj.lidar import RAY_DIRECTIONS
from bipedal_mj.physics import BipedPhysics
from bipedal_mj.terrain import Terrain
from bipedal_mj.tiles import ground_pieces, obstacle_pieces

VIEW_W, VIEW_H = VIEWPORT_W / SCALE, VIEWPORT_H / SCALE  # world units Box2D's window shows
SKY = (215 / 255, 215 / 255, 1.0, 1.0)
GRASS = (76 / 255, 230 / 255, 76 / 255, 1.0)
SOIL = (102 / 255, 153 / 255, 76 / 255, 1.0)
OBSTACLE = (1.0, 1.0, 1.0, 1.0)
LIDAR = (1.0, 0.0, 0.0, 0.5)

_NO_GL_HELP = (
    "MuJoCo could not create an OpenGL context for offscreen rendering. On a machine without a "
    "display, install Mesa's EGL (Debian: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri) "
    "and set MUJOCO_GL=egl, or install OSMesa (libosmesa6) and set MUJOCO_GL=osmesa."
)


class SideView:
    """Renders the walker and the whole visible course (not just the physics tiles)."""

    def __init__(self, physics: BipedPhysics, width: int, height: int, draw_lidar: bool) -> None:
        model = physics.model
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width, max_geom=2000)
        except Exception as err:  # the GL error types differ by backend
            raise RuntimeError(f"{_NO_GL_HELP} ({type(err).__name__}: {err})") from err
        self._physics = physics
        self._camera = physics.index.side_camera
        self._draw_lidar = draw_lidar
        self._option = mujoco.MjvOption()
        self._option.geomgroup[physics.index.terrain_group] = 0  # tiles: drawn from the course
        self._terrain: Terrain | None = None
        self._scenery: list[tuple] = []  # (x_min, x_max, pos, size, quat, rgba) per box

    def render(self, lidar: np.ndarray | None) -> np.ndarray:
        physics = self._physics
        data = physics.data(0)
        readings = physics.readings([0])
        x, y = float(readings.x[0]), float(readings.y[0])
        scroll = x - VIEW_W / 5  # Box2D keeps the hull a fifth of the way into its window
        physics.model.cam_pos[self._camera, 0] = scroll + VIEW_W / 2
        physics.model.cam_pos[self._camera, 2] = VIEW_H / 2
        # The batch hands over the state; compute the poses (and the moved camera's) here.
        mujoco.mj_kinematics(physics.model, data)
        mujoco.mj_camlight(physics.model, data)
        self._renderer.update_scene(data, camera=self._camera, scene_option=self._option)
        scene = self._renderer.scene
        self._add_box(scene, [scroll + VIEW_W / 2, 5.0, VIEW_H / 2], [VIEW_W, 0.01, VIEW_H], SKY)
        if physics.terrains[0] is not self._terrain:
            self._terrain = physics.terrains[0]
            self._scenery = _scenery(self._terrain)
        for x_min, x_max, pos, size, quat, rgba in self._scenery:
            if x_max >= scroll and x_min <= scroll + VIEW_W:
                self._add_box(scene, pos, size, rgba, quat)
        if self._draw_lidar and lidar is not None:
            origin = np.array([x, 0.5, y])  # behind the walker, as seen from the camera
            for direction, fraction in zip(RAY_DIRECTIONS, lidar, strict=True):
                end = origin + direction * fraction * LIDAR_RANGE
                self._add_line(scene, origin, end)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()

    @staticmethod
    def _add_box(scene, pos, size, rgba, quat=None) -> None:
        if scene.ngeom >= scene.maxgeom:
            return
        mat = np.eye(3).ravel()
        if quat is not None:
            mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=np.float64))
        mujoco.mjv_initGeom(
            scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_BOX,
            np.asarray(size, dtype=np.float64), np.asarray(pos, dtype=np.float64), mat,
            np.asarray(rgba, dtype=np.float32),
        )  # fmt: skip
        scene.ngeom += 1

    @staticmethod
    def _add_line(scene, start, end) -> None:
        if scene.ngeom >= scene.maxgeom:
            return
        geom = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3),
                            np.eye(3).ravel(), np.asarray(LIDAR, dtype=np.float32))  # fmt: skip
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_LINE, 1.0, start, end)
        scene.ngeom += 1


def _scenery(terrain: Terrain) -> list:
    """Boxes that draw the course as Box2D does: grass edges over soil, white obstacles."""
    boxes = []
    ground = ground_pieces(terrain)
    for i in range(len(ground.pos)):
        x0, x1 = terrain.x[i], terrain.x[i + 1]
        low = min(terrain.y[i], terrain.y[i + 1])
        boxes.append((x0, x1, [(x0 + x1) / 2, 0.5, low / 2], [TERRAIN_STEP / 2, 0.5, low / 2],
                      None, SOIL))  # fmt: skip
        boxes.append((x0, x1, ground.pos[i] + [0, 0.4, 0], ground.size[i], ground.quat[i], GRASS))
    obstacles = obstacle_pieces(terrain)
    for i in range(len(obstacles.pos)):
        boxes.append((obstacles.x_min[i], obstacles.x_max[i], obstacles.pos[i] + [0, -0.2, 0],
                      obstacles.size[i], obstacles.quat[i], OBSTACLE))  # fmt: skip
    return boxes
