import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering in tests, whatever the machine

import bipedal_mj  # noqa: E402,F401  (registers the env ids)


def box2d_available() -> bool:
    try:
        import Box2D  # noqa: F401
    except ImportError:
        return False
    return True


requires_box2d = pytest.mark.skipif(
    not box2d_available(), reason='Box2D is not installed (pip install -e ".[box2d]")'
)
