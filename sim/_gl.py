"""Choose MuJoCo's OpenGL backend before ``mujoco`` is first imported.

MuJoCo reads ``MUJOCO_GL`` once, at import time. A value the user set is respected; otherwise
the default is ``egl``, which renders off-screen without a display (through Mesa on a CPU).
:func:`sim.render.backend.backend_status` probes whether rendering actually works. Only
``sim/__init__.py`` calls :func:`configure`: every submodule is imported after it.
"""

from __future__ import annotations

import os
import sys

DEFAULT_BACKEND = "egl"
BACKENDS = ("egl", "osmesa", "glfw")

USER_BACKEND: str | None = os.environ.get("MUJOCO_GL")
"""The backend the user chose before ``sim`` was imported, or ``None`` (then ours may change)."""


def configure() -> str:
    """Set ``MUJOCO_GL`` to the default unless the user chose one; return the backend."""
    if "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", DEFAULT_BACKEND)
    return os.environ.get("MUJOCO_GL", DEFAULT_BACKEND)
