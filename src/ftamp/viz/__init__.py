"""Visualisation: scene snapshots and offscreen rendering (MuJoCo, EGL/OSMesa).

:class:`SceneSnapshot` is the structure the rest of the library hands to renderers;
:func:`render_png` writes PNG files. Importing this package does not import :mod:`mujoco` (nor
choose a GL backend); the first render does.
"""

from ftamp.viz.render import (
    Camera, OffscreenGLError, backend, clear_render_cache, default_camera, render_arrays,
    render_png, render_stats,
)
from ftamp.viz.snapshot import (
    DEFAULT_BODY_RGBA, DEFAULT_ROBOT_RGBA, BodyState, RobotState, SceneSnapshot,
)

__all__ = [
    "BodyState", "Camera", "DEFAULT_BODY_RGBA", "DEFAULT_ROBOT_RGBA", "OffscreenGLError",
    "RobotState", "SceneSnapshot", "backend", "clear_render_cache", "default_camera",
    "render_arrays", "render_png", "render_stats",
]
