"""Whether this process can open a window, and the headless OpenGL default that follows.

On Linux a window needs an X11 or Wayland display (``DISPLAY`` or ``WAYLAND_DISPLAY``). Without
one, MuJoCo's default GLFW backend cannot render at all, so :func:`use_egl_if_headless` (called
when :mod:`bento_gym` is imported) selects the EGL backend for off-screen rendering unless the
user already chose one with ``MUJOCO_GL``.
"""

from __future__ import annotations

import os
import sys

__all__ = ["has_display", "use_egl_if_headless"]


def has_display() -> bool:
    """True unless this is Linux with neither ``DISPLAY`` nor ``WAYLAND_DISPLAY`` set."""
    if not sys.platform.startswith("linux"):
        return True  # macOS and Windows have their own window systems
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def use_egl_if_headless() -> None:
    """Set ``MUJOCO_GL=egl`` (and PyOpenGL's platform to match) if unset and there is no display.

    Must run before MuJoCo's rendering modules are imported: they read these variables once.
    """
    if "MUJOCO_GL" not in os.environ and not has_display():
        os.environ["MUJOCO_GL"] = "egl"
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
