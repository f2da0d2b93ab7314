"""Off-screen OpenGL for MuJoCo: which backend renders here, checked once per process.

The backend is fixed when ``mujoco`` is first imported; ``import sim`` sets ``MUJOCO_GL=egl``
unless the user chose one (``sim._gl``). :func:`backend_status` checks, once per process and in
a subprocess, that the backend really renders, and falls back to ``osmesa`` when the user chose
none and MuJoCo is not imported yet. :func:`active_backend` and :func:`context_info` say which
backend this process renders through (read from MuJoCo and from the GL platform, not from
``MUJOCO_GL``). Contexts still open at exit are freed by :func:`sim._gl.close_at_exit`.

This module imports ``mujoco`` only inside functions, so that it loads (and can explain what is
wrong) even when MuJoCo's import fails on a bad ``MUJOCO_GL``.
"""

from __future__ import annotations

import ctypes.util
import os
import subprocess
import sys
from typing import Any

from .. import _gl

__all__ = [
    "BACKEND_LIBRARIES",
    "FALLBACK_BACKENDS",
    "RenderUnavailableError",
    "active_backend",
    "backend_status",
    "check_backend",
    "child_environ",
    "context_info",
    "missing_library",
    "mujoco_module",
]

FALLBACK_BACKENDS = ("egl", "osmesa")
"""Backends tried, in order, when the user did not set ``MUJOCO_GL``."""

BACKEND_LIBRARIES: dict[str, tuple[str, str]] = {
    "egl": ("EGL", "libegl1 libopengl0 libgl1-mesa-dri"),
    "osmesa": ("OSMesa", "libosmesa6"),
}
"""Per headless backend: the shared library PyOpenGL loads, and the Debian packages that ship it
(with Mesa's software renderer, llvmpipe)."""

_PROBE = """
import mujoco
model = mujoco.MjModel.from_xml_string(
    "<mujoco><worldbody><light pos='0 0 2'/><geom type='sphere' size='0.1'/></worldbody></mujoco>"
)
model.vis.quality.offsamples = 0
data = mujoco.MjData(model)
mujoco.mj_forward(model, data)
with mujoco.Renderer(model, 16, 16) as renderer:
    renderer.update_scene(data)
    image = renderer.render()
assert image.shape == (16, 16, 3), image.shape
"""

_STATUS: dict[str, str | None] = {}


def mujoco_module() -> Any:
    """The ``mujoco`` module, imported on demand (its import fails on a bad ``MUJOCO_GL``)."""
    import mujoco  # noqa: PLC0415

    return mujoco


class RenderUnavailableError(RuntimeError):
    """Off-screen rendering does not work here; the message says why in one sentence."""


def active_backend() -> str:
    """The backend this process renders through: MuJoCo's, once imported, else ``MUJOCO_GL``.

    Returns:
        ``"egl"``, ``"osmesa"``, ``"glfw"``, ``"none"`` (see :func:`sim._gl.mujoco_backend`), or
        before MuJoCo's import the ``MUJOCO_GL`` it will read.
    """
    return _gl.mujoco_backend() or os.environ.get("MUJOCO_GL", _gl.DEFAULT_BACKEND)


def missing_library(backend: str) -> str | None:
    """Why ``backend``'s shared library cannot be found, with the packages to install, or None.

    Only the library is looked for (``ctypes.util.find_library``); :func:`backend_status`
    renders to know that the backend works.
    """
    if backend not in BACKEND_LIBRARIES:
        return None
    library, packages = BACKEND_LIBRARIES[backend]
    if ctypes.util.find_library(library) is not None:
        return None
    return f"lib{library} is not installed (Debian: apt-get install {packages})"


def context_info() -> dict[str, Any]:
    """What the GL context current in this thread is, asked of MuJoCo and the GL platform.

    Call it right after a render (MuJoCo leaves its context current). ``current`` is whether the
    platform API of :func:`active_backend` (``eglGetCurrentContext`` for EGL,
    ``OSMesaGetCurrentContext`` for OSMesa, ``glfwGetCurrentContext`` for GLFW) has a current
    context: a backend that silently fell back to another one would answer False.

    Returns:
        ``backend`` (str), ``current`` (bool), and the GL strings ``vendor``, ``renderer`` and
        ``version`` (str, empty without a current context).
    """
    backend = active_backend()
    current = _platform_has_current_context(backend)
    strings = dict.fromkeys(("vendor", "renderer", "version"), "")
    if current:
        from OpenGL import GL  # noqa: PLC0415 (PyOpenGL comes with mujoco)

        for key in strings:
            strings[key] = (GL.glGetString(getattr(GL, f"GL_{key.upper()}")) or b"").decode()
    return {"backend": backend, "current": current, **strings}


def _platform_has_current_context(backend: str) -> bool:
    # Only the active backend's API is asked: loading another one would change PyOpenGL's
    # platform for the whole process.
    if backend == "egl":
        from mujoco.egl import egl_ext  # noqa: PLC0415

        return bool(egl_ext.eglGetCurrentContext())
    if backend == "osmesa":
        from OpenGL import osmesa  # noqa: PLC0415

        return bool(osmesa.OSMesaGetCurrentContext())
    if backend == "glfw":
        import glfw  # noqa: PLC0415

        return bool(glfw.get_current_context())
    return False


def child_environ(backend: str) -> dict[str, str]:
    """The environment for a child process that renders through ``backend``.

    It is this process's, with ``MUJOCO_GL=backend`` and ``PYOPENGL_PLATFORM`` as the user set it
    (MuJoCo's import here set it to this process's backend, which another backend refuses).
    """
    env = dict(os.environ, MUJOCO_GL=backend)
    env.pop("PYOPENGL_PLATFORM", None)
    if _gl.USER_PYOPENGL_PLATFORM is not None:
        env["PYOPENGL_PLATFORM"] = _gl.USER_PYOPENGL_PLATFORM
    return env


def _probe(backend: str, timeout: float = 90.0) -> str | None:
    """Render a tiny model under ``backend`` in a subprocess; None if it works, else why not."""
    missing = missing_library(backend)
    if missing is not None:
        return missing
    env = child_environ(backend)
    try:
        done = subprocess.run(
            [sys.executable, "-c", _PROBE],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
    except subprocess.TimeoutExpired:
        return f"the test render did not finish within {timeout:.0f} s"
    if done.returncode == 0:
        return None
    lines = [line.strip() for line in done.stderr.strip().splitlines() if line.strip()]
    return lines[-1] if lines else f"the test render exited with status {done.returncode}"


def backend_status() -> str | None:
    """Whether MuJoCo can render off-screen here; probed once per process.

    When the user set ``MUJOCO_GL``, or MuJoCo is already imported, only the backend in use is
    tried. Otherwise ``egl`` then ``osmesa`` are tried, and the first that works is selected.

    Returns:
        None when rendering works, else one sentence saying why not and what to do.
    """
    key = active_backend()
    if key not in _STATUS:
        status = _status()
        _STATUS[key] = status
        _STATUS[active_backend()] = status  # the fallback may have switched MUJOCO_GL
    return _STATUS[key]


def _status() -> str | None:
    if _gl.imported_without_headless_backend():
        return (
            f"Off-screen rendering is unavailable: {_gl.IMPORTED_FIRST.format(why=_gl.NO_DISPLAY)}"
        )
    fixed = _gl.mujoco_backend()
    if fixed == "none":
        return (
            f"Off-screen rendering is unavailable: MuJoCo was imported with "
            f"MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r}, which gives it no OpenGL context; "
            "start Python with MUJOCO_GL=egl or osmesa."
        )
    chosen = fixed or _gl.USER_BACKEND
    if chosen is None:
        return _fallback_status()
    reason = _probe(chosen)
    if reason is None:
        return None
    if fixed == "glfw" and _gl.USER_BACKEND is None:
        why = f"which cannot render here ({reason})"
        return f"Off-screen rendering is unavailable: {_gl.IMPORTED_FIRST.format(why=why)}"
    if _gl.USER_BACKEND is None and fixed in FALLBACK_BACKENDS:
        # sim's default was fixed by MuJoCo's import: say which backend would work instead.
        others = [b for b in FALLBACK_BACKENDS if b != fixed and _probe(b) is None]
        if others:
            return (
                f"Off-screen rendering is unavailable in this process: MuJoCo was imported "
                f"with MUJOCO_GL={fixed}, which cannot render ({reason}), but {others[0]} can; "
                f"run again with MUJOCO_GL={others[0]}."
            )
    return (
        f"Off-screen rendering is unavailable: MUJOCO_GL={chosen} cannot render "
        f"({reason}); set MUJOCO_GL to egl or osmesa, or unset it."
    )


def _fallback_status() -> str | None:
    """Try each fallback backend before MuJoCo's import; select the first that renders."""
    reasons = {}
    for backend in FALLBACK_BACKENDS:
        reasons[backend] = _probe(backend)
        if reasons[backend] is None:
            os.environ["MUJOCO_GL"] = backend
            return None
    detail = "; ".join(f"{b}: {r}" for b, r in reasons.items())
    return f"Off-screen rendering is unavailable: neither egl nor osmesa can render ({detail})."


def check_backend() -> None:
    """Raise :class:`RenderUnavailableError` unless off-screen rendering works.

    Raises:
        RenderUnavailableError: With the sentence from :func:`backend_status`.
    """
    status = backend_status()
    if status is not None:
        raise RenderUnavailableError(status)
