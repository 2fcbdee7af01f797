"""BipedalWalker-v3 on MuJoCo: ``gymnasium.make("PlanarBiped-v1")`` after ``import bipedal_mj``."""

from bipedal_mj._gl import choose_gl_backend

choose_gl_backend()  # before anything imports mujoco, so headless rendering finds EGL

from bipedal_mj.env import PlanarBipedEnv  # noqa: E402
from bipedal_mj.registration import register_envs  # noqa: E402

register_envs()

__all__ = ["PlanarBipedEnv", "register_envs"]
__version__ = "0.1.0"
