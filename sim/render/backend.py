"""Off-screen OpenGL for MuJoCo: which backend renders here, checked once per process.

The backend is fixed when ``mujoco`` is first imported; ``import sim`` sets ``MUJOCO_GL=egl``
unless the user chose one (``sim._gl``). :func:`backend_status` checks, once per process and in
a subprocess, that the backend really renders, and falls back to ``osmesa`` when the user chose
none. This module imports ``mujoco`` only inside functions, so that it loads (and can explain
what is wrong) even when MuJoCo's import fails on a bad ``MUJOCO_GL``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from typing import Any

from .. import _gl

__all__ = [
    "FALLBACK_BACKENDS",
    "RenderUnavailableError",
    "backend_status",
    "check_backend",
    "mujoco_module",
]

FALLBACK_BACKENDS = ("egl", "osmesa")
"""Backends tried, in order, when the user did not set ``MUJOCO_GL``."""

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


def _probe(backend: str, timeout: float = 90.0) -> str | None:
    """Render a tiny model under ``backend`` in a subprocess; None if it works, else why not."""
    env = dict(os.environ, MUJOCO_GL=backend)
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


def _user_backend() -> str | None:
    """The ``MUJOCO_GL`` the user set, or None when ``sim._gl`` supplied the default."""
    return _gl.USER_BACKEND


def backend_status() -> str | None:
    """Whether MuJoCo can render off-screen here; probed once per process.

    When the user set ``MUJOCO_GL``, only that backend is tried. Otherwise ``egl`` then
    ``osmesa`` are tried, and a working fallback is selected (if ``mujoco`` is not imported yet).

    Returns:
        None when rendering works, else one sentence saying why not and what to do.
    """
    key = os.environ.get("MUJOCO_GL", "")
    if key in _STATUS:
        return _STATUS[key]
    user = _user_backend()
    if user is not None:
        reason = _probe(user)
        status = (
            None
            if reason is None
            else f"Off-screen rendering is unavailable: MUJOCO_GL={user} cannot render "
            f"({reason}); set MUJOCO_GL to egl or osmesa, or unset it."
        )
    else:
        reasons = {}
        status = None
        for backend in FALLBACK_BACKENDS:
            reasons[backend] = _probe(backend)
            if reasons[backend] is None:
                break
        working = [b for b, r in reasons.items() if r is None]
        current = os.environ.get("MUJOCO_GL", _gl.DEFAULT_BACKEND)
        if not working:
            detail = "; ".join(f"{b}: {r}" for b, r in reasons.items())
            status = (
                f"Off-screen rendering is unavailable: neither egl nor osmesa can render ({detail})"
                "; install Mesa's EGL (libegl1) or OSMesa (libosmesa6)."
            )
        elif working[0] != current:
            if "mujoco" not in sys.modules:
                os.environ["MUJOCO_GL"] = working[0]
            else:
                status = (
                    f"Off-screen rendering is unavailable in this process: MuJoCo was imported "
                    f"with MUJOCO_GL={current}, which cannot render, but {working[0]} can; "
                    f"run again with MUJOCO_GL={working[0]}."
                )
    _STATUS[key] = status
    _STATUS[os.environ.get("MUJOCO_GL", "")] = status
    return status


def check_backend() -> None:
    """Raise :class:`RenderUnavailableError` unless off-screen rendering works.

    Raises:
        RenderUnavailableError: With the sentence from :func:`backend_status`.
    """
    status = backend_status()
    if status is not None:
        raise RenderUnavailableError(status)
