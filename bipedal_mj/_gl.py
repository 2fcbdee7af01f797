"""Picks MuJoCo's OpenGL backend before ``mujoco`` is imported, so rendering works headless."""

from __future__ import annotations

import ctypes.util
import os
import sys
import warnings


def choose_gl_backend() -> str | None:
    """Set ``MUJOCO_GL`` to egl (or osmesa) when there is no display and the user chose none."""
    if "MUJOCO_GL" in os.environ or sys.platform in ("darwin", "win32"):
        return os.environ.get("MUJOCO_GL")
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None  # GLFW opens a window-system context
    if ctypes.util.find_library("EGL"):
        backend = "egl"
    elif ctypes.util.find_library("OSMesa"):
        backend = "osmesa"
        warnings.warn(
            "bipedal_mj: no display and no EGL library found; rendering with OSMesa, which is "
            "slow. Install libegl1 and libegl-mesa0 (Debian) for EGL.",
            stacklevel=2,
        )
    else:
        return None  # rendering will fail; bipedal_mj.rendering explains how to fix it
    os.environ["MUJOCO_GL"] = backend
    return backend
