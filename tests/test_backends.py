"""Both off-screen backends for real: EGL and OSMesa render the same frames, each through the
context it was asked for, free their contexts before exit, and importing ``mujoco`` before
``sim`` gives a clear warning and error instead of a crash.

MuJoCo fixes its backend when it is imported, so every render here runs in a subprocess with its
own ``MUJOCO_GL``. Each backend's subprocess is run once per module and read by several tests.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import weakref
from dataclasses import dataclass

import numpy as np
import pytest

import sim  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
from sim import _gl
from sim.render import backend

HEADLESS = ("egl", "osmesa")


def _needs(name: str):
    """A pytest param for backend ``name``, skipped (saying what to install) without its library."""
    missing = backend.missing_library(name)
    reason = f"MUJOCO_GL={name} cannot be tested here: {missing}"
    return pytest.param(name, marks=pytest.mark.skipif(missing is not None, reason=reason))


BACKENDS = [_needs(name) for name in HEADLESS]

# Renders the (2, 2) reach trial of the shipped arm with its overlays, then leaves two contexts
# open on purpose for the exit to free: an abandoned frame generator (its FrameRenderer) and a
# gymnasium env. ``mujoco`` is imported before ``sim`` on purpose: with MUJOCO_GL set, that is fine.
_RENDER = """
import json, sys, warnings
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import mujoco
    import sim
import gymnasium
import numpy as np
from sim.pipeline import scene
from sim.render import backend, frames

trial = sim.run_trial((2.0, 2.0))
model = scene.load_arm5()
abandoned = frames.trial_frames(trial, model, width=160, height=120, fps=5)
np.save(sys.argv[1], np.stack([next(abandoned) for _ in range(4)]))
info = backend.context_info()
env = gymnasium.make(sim.ENV_ID, render_mode="rgb_array", width=64, height=48)
env.reset(seed=0)
env.render()
libraries = sorted(
    {line.split()[-1].rsplit("/", 1)[-1] for line in open("/proc/self/maps") if ".so" in line}
)
caught = [str(w.message) for w in caught]
print(json.dumps({"info": info, "libraries": libraries, "warnings": caught}))
"""

# The issue-12 pitfall: mujoco imported first with no MUJOCO_GL and no display.
_IMPORTED_FIRST = """
import json, warnings
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import mujoco
    import sim
from sim.pipeline import scene
from sim.render import backend, frames
try:
    frames.FrameRenderer(scene.load_arm5(), width=64, height=48)
    error = None
except backend.RenderUnavailableError as exc:
    error = str(exc)
caught = [(w.category.__name__, str(w.message), w.filename, w.lineno) for w in caught]
print(json.dumps({"warnings": caught, "error": error, "active": backend.active_backend()}))
"""


def _environ(**changes: str | None) -> dict[str, str]:
    """This process's environment with ``changes`` (None removes a variable)."""
    environ = dict(os.environ)
    for key, value in changes.items():
        if value is None:
            environ.pop(key, None)
        else:
            environ[key] = value
    return environ


@dataclass
class Run:
    """What a render subprocess left: exit status, stderr, frames and its JSON report."""

    returncode: int
    stderr: str
    frames: np.ndarray | None
    report: dict


@pytest.fixture(scope="module")
def rendered(tmp_path_factory) -> dict[str, Run]:
    """The render subprocess of each installed backend, run once, side by side."""
    folder = tmp_path_factory.mktemp("backends")
    started = {
        name: subprocess.Popen(
            [sys.executable, "-c", _RENDER, str(folder / f"{name}.npy")],
            env=backend.child_environ(name),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for name in HEADLESS
        if backend.missing_library(name) is None
    }
    runs = {}
    for name, process in started.items():
        stdout, stderr = process.communicate(timeout=180)
        ok = process.returncode == 0
        runs[name] = Run(
            process.returncode,
            stderr,
            np.load(folder / f"{name}.npy") if ok else None,
            json.loads(stdout.strip().splitlines()[-1]) if ok else {},
        )
    return runs


def _run(rendered: dict[str, Run], name: str) -> Run:
    run = rendered[name]
    assert run.returncode == 0, f"MUJOCO_GL={name} render failed:\n{run.stderr}"
    return run


@pytest.mark.parametrize("name", BACKENDS)
def test_the_backend_that_renders_is_the_one_asked_for(rendered, name):
    run = _run(rendered, name)
    info, frames = run.report["info"], run.frames
    assert info["backend"] == name  # MuJoCo's context class, not MUJOCO_GL
    assert info["current"], f"no current {name} context after a render: {info}"
    assert info["renderer"] and info["version"]
    # A silent fallback would load the other platform's library instead.
    loaded = " ".join(run.report["libraries"])
    own, other = ("libEGL", "libOSMesa") if name == "egl" else ("libOSMesa", "libEGL")
    assert own in loaded and other not in loaded, run.report["libraries"]
    assert frames.shape == (4, 120, 160, 3) and frames.std() > 10


@pytest.mark.skipif(
    any(backend.missing_library(name) for name in HEADLESS),
    reason="needs both backends: "
    + "; ".join(filter(None, (backend.missing_library(name) for name in HEADLESS))),
)
def test_egl_and_osmesa_render_the_same_frames(rendered):
    egl, osmesa = _run(rendered, "egl"), _run(rendered, "osmesa")
    assert egl.frames.shape == osmesa.frames.shape
    diff = np.abs(egl.frames.astype(int) - osmesa.frames.astype(int))
    if egl.report["info"]["renderer"] == osmesa.report["info"]["renderer"]:
        # The same rasterizer behind both (Mesa's llvmpipe here): measured pixel-identical.
        assert diff.max() == 0, f"{(diff.max(axis=-1) > 0).mean():.2%} of pixels differ"
    else:
        # Different rasterizers (EGL on a GPU): edges may differ, the picture may not.
        assert diff.mean() < 3 and (diff.max(axis=-1) > 64).mean() < 0.01


@pytest.mark.parametrize("name", BACKENDS)
def test_contexts_left_open_are_freed_before_exit_without_a_traceback(rendered, name):
    stderr = _run(rendered, name).stderr
    assert "Exception ignored" not in stderr and "Traceback" not in stderr, stderr
    assert stderr.strip() == ""


@pytest.mark.parametrize("name", BACKENDS)
def test_importing_mujoco_first_with_mujoco_gl_set_gives_no_warning(rendered, name):
    assert _run(rendered, name).report["warnings"] == []


def test_importing_mujoco_before_sim_without_a_backend_warns_and_raises_a_clear_error():
    done = subprocess.run(
        [sys.executable, "-c", _IMPORTED_FIRST],
        env=_environ(MUJOCO_GL=None, PYOPENGL_PLATFORM=None, DISPLAY=None, WAYLAND_DISPLAY=None),
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr and "FatalError" not in done.stderr
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["active"] == "glfw"
    [(category, message, filename, lineno)] = report["warnings"]
    assert category == "HeadlessBackendWarning"
    assert (filename, lineno) == ("<string>", 6)  # the user's ``import sim`` line
    for sentence in (message, report["error"]):
        assert "import sim before mujoco" in sentence and "MUJOCO_GL=egl" in sentence
        assert sentence.endswith(".") and sentence.count(". ") == 0 and "\n" not in sentence


def test_a_missing_library_names_the_debian_package(monkeypatch):
    monkeypatch.setattr(backend.ctypes.util, "find_library", lambda name: None)
    assert "apt-get install libosmesa6" in backend.missing_library("osmesa")
    assert "apt-get install libegl1" in backend.missing_library("egl")
    assert backend.missing_library("glfw") is None  # not a headless backend: nothing to say


def test_the_active_backend_is_read_from_mujoco_not_from_the_environment(monkeypatch):
    import mujoco

    expected = mujoco.GLContext.__module__.rsplit(".", 1)[-1]
    monkeypatch.setenv("MUJOCO_GL", "osmesa" if expected == "egl" else "egl")
    assert backend.active_backend() == expected


@pytest.fixture
def before_import(monkeypatch):
    """``backend_status`` as if MuJoCo were not imported and the user chose nothing."""
    monkeypatch.setattr(backend, "_STATUS", {})
    monkeypatch.setattr(_gl, "mujoco_backend", lambda: None)
    monkeypatch.setattr(_gl, "USER_BACKEND", None)
    monkeypatch.setenv("MUJOCO_GL", "egl")
    return monkeypatch


def test_without_a_choice_the_first_backend_that_renders_is_selected(before_import):
    before_import.setattr(backend, "_probe", lambda name: None if name == "osmesa" else "no EGL")
    assert backend.backend_status() is None
    assert os.environ["MUJOCO_GL"] == "osmesa"


def test_without_a_working_backend_the_status_lists_each_reason(before_import):
    before_import.setattr(backend, "_probe", lambda name: f"no {name} here")
    status = backend.backend_status()
    assert "egl: no egl here" in status and "osmesa: no osmesa here" in status
    assert os.environ["MUJOCO_GL"] == "egl"


def test_a_default_fixed_by_mujoco_that_cannot_render_names_the_one_that_can(before_import):
    before_import.setattr(_gl, "mujoco_backend", lambda: "egl")
    before_import.setattr(backend, "_probe", lambda name: None if name == "osmesa" else "no EGL")
    status = backend.backend_status()
    assert "MUJOCO_GL=egl" in status and "run again with MUJOCO_GL=osmesa" in status


def test_a_user_choice_that_cannot_render_is_reported_not_replaced(before_import):
    before_import.setattr(_gl, "USER_BACKEND", "osmesa")
    before_import.setenv("MUJOCO_GL", "osmesa")
    before_import.setattr(backend, "_probe", lambda name: None if name == "egl" else "no OSMesa")
    status = backend.backend_status()
    assert "MUJOCO_GL=osmesa cannot render (no OSMesa)" in status
    assert os.environ["MUJOCO_GL"] == "osmesa"


def test_closing_at_exit_closes_each_renderer_still_alive_once(monkeypatch):
    monkeypatch.setattr(_gl, "_OPEN", weakref.WeakSet())  # leave this process's renderers be
    closed = []

    class Context:
        def close(self):
            closed.append(self)

    alive, dropped = Context(), Context()
    _gl.close_at_exit(alive)
    _gl.close_at_exit(dropped)
    del dropped
    _gl._close_open_contexts()
    _gl._close_open_contexts()
    assert closed == [alive]


def test_a_child_process_gets_the_users_pyopengl_platform_not_mujocos(monkeypatch):
    monkeypatch.setenv("PYOPENGL_PLATFORM", "egl")  # what MuJoCo's EGL module sets on import
    monkeypatch.setattr(_gl, "USER_PYOPENGL_PLATFORM", None)
    child = backend.child_environ("osmesa")
    assert child["MUJOCO_GL"] == "osmesa" and "PYOPENGL_PLATFORM" not in child
    monkeypatch.setattr(_gl, "USER_PYOPENGL_PLATFORM", "osmesa")
    assert backend.child_environ("osmesa")["PYOPENGL_PLATFORM"] == "osmesa"
