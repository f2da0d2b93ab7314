"""Choose MuJoCo's OpenGL backend before ``mujoco`` is first imported; free GL contexts at exit.

MuJoCo reads ``MUJOCO_GL`` once, at import time. A value the user set is respected; otherwise
the default is ``egl``, which renders off-screen without a display (through Mesa on a CPU).
:func:`sim.render.backend.backend_status` probes whether rendering actually works. Only
``sim/__init__.py`` calls :func:`configure`: every submodule is imported after it.

When ``mujoco`` was imported before ``sim`` with no ``MUJOCO_GL``, MuJoCo has already chosen its
windowed ``glfw`` backend, which cannot render without a display: :func:`configure` then warns
(:class:`HeadlessBackendWarning`) instead of leaving the first render to fail deep in MuJoCo.

:func:`close_at_exit` frees renderers still open when the interpreter exits. It lives here, at
the bottom of the layers, so that every layer that makes a GL context (``render``, ``gym``) can
use it.
"""

from __future__ import annotations

import atexit
import functools
import os
import sys
import warnings
import weakref
from typing import Any, Protocol, TypeVar

DEFAULT_BACKEND = "egl"
BACKENDS = ("egl", "osmesa", "glfw")

USER_BACKEND: str | None = os.environ.get("MUJOCO_GL")
"""The backend the user chose before ``sim`` was imported, or ``None`` (then ours may change)."""

USER_PYOPENGL_PLATFORM: str | None = os.environ.get("PYOPENGL_PLATFORM")
"""PyOpenGL's platform as the user set it before ``sim`` was imported, or ``None``. MuJoCo's EGL
and OSMesa modules set ``PYOPENGL_PLATFORM`` to their own name on import and refuse any other, so a
child process that renders through another backend must not inherit MuJoCo's value."""

IMPORTED_FIRST = (
    "mujoco was imported before sim with no MUJOCO_GL set, so MuJoCo renders through glfw, "
    "{why}; import sim before mujoco, or start Python with MUJOCO_GL=egl (or osmesa)."
)
"""The one sentence said when MuJoCo chose ``glfw`` before ``sim`` could choose a headless one
(``why``: what is wrong with glfw here)."""

NO_DISPLAY = "which needs a display and there is none"
"""Why ``glfw`` cannot render on a machine without a window system."""


class HeadlessBackendWarning(RuntimeWarning):
    """MuJoCo was imported before ``sim`` chose a headless backend; rendering will not work."""


def has_display() -> bool:
    """Whether a window system is reachable (``DISPLAY`` or ``WAYLAND_DISPLAY`` is set)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def mujoco_backend() -> str | None:
    """The backend the imported ``mujoco`` renders through, or None before it is imported.

    Read from the class MuJoCo chose at its import (``mujoco.GLContext``): ``"egl"``,
    ``"osmesa"``, ``"glfw"`` (also MuJoCo's choice when ``MUJOCO_GL`` was unset), ``"cgl"``, or
    ``"none"`` (``MUJOCO_GL=disable``, or the backend's Python module failed to import).
    """
    mujoco = sys.modules.get("mujoco")
    if mujoco is None:
        return None
    context = getattr(mujoco, "GLContext", None)
    module = getattr(context, "__module__", "") or ""
    name = module.rsplit(".", 1)[-1]
    return name if module.startswith("mujoco.") and name in (*BACKENDS, "cgl") else "none"


def imported_without_headless_backend() -> bool:
    """Whether ``mujoco`` was imported before ``sim`` on ``glfw`` with no display to use."""
    return mujoco_backend() == "glfw" and not has_display()


def configure() -> str:
    """Set ``MUJOCO_GL`` to the default unless the user chose one; return the backend.

    Warns with :class:`HeadlessBackendWarning` when ``mujoco`` is already imported without a
    backend that can render here (the sentence of :data:`IMPORTED_FIRST`).
    """
    if "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", DEFAULT_BACKEND)
    elif imported_without_headless_backend():
        # stacklevel 3: configure <- sim/__init__ <- the user's ``import sim`` (import machinery
        # frames are skipped by the warnings module).
        warnings.warn(IMPORTED_FIRST.format(why=NO_DISPLAY), HeadlessBackendWarning, stacklevel=3)
    return os.environ.get("MUJOCO_GL", DEFAULT_BACKEND)


class _Closable(Protocol):
    def close(self) -> None: ...


_C = TypeVar("_C", bound=_Closable)
_OPEN: weakref.WeakSet[Any] = weakref.WeakSet()


def close_at_exit(context: _C) -> _C:
    """Close ``context`` when the interpreter exits, if it is still alive then; return it.

    A renderer still open at exit is otherwise freed by its ``__del__`` while the interpreter
    tears modules down, and MuJoCo's OSMesa context then fails to free itself and prints an
    ``Exception ignored in ... __del__`` traceback. ``atexit`` hooks run before that teardown. Ours
    is registered on first use, that is after the first context was made and MuJoCo's EGL module
    registered its display's teardown; hooks run last in, first out, so contexts go first.

    Args:
        context: An object with ``close()`` that may be called more than once (MuJoCo's
            ``Renderer``, :class:`~sim.render.frames.FrameRenderer`); held by a weak reference.
    """
    _register_exit_hook()
    _OPEN.add(context)
    return context


@functools.cache
def _register_exit_hook() -> None:
    atexit.register(_close_open_contexts)


def _close_open_contexts() -> None:
    for context in list(_OPEN):
        context.close()
    _OPEN.clear()
