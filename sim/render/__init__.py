"""Off-screen rendering: the GL backend, frames with overlays, and mp4/gif clips.

Modules: ``backend`` (which OpenGL backend renders here, checked once per process),
``overlay`` (curve, control polygon, target, trail, attempts and contacts drawn into MuJoCo's
scene), ``frames`` (:class:`~sim.render.frames.FrameRenderer`, a trial's frames), ``clips``
(:func:`~sim.render.clips.write_clip`, :func:`~sim.render.clips.render_trial`).

It may import :mod:`sim.pipeline` (to rebuild a trial's scene), :mod:`bezier_ik`, numpy,
imageio and MuJoCo (on demand); nothing below it imports it.
"""
