"""The MuJoCo pipeline: from a target to a :class:`~sim.pipeline.result.TrialResult`.

Layers inside, each importing only those below it::

    runner      many trials over worker processes (a pool that survives dying workers)
    trial       solve -> schedule -> simulate -> record
    track       ``track`` motion: certified re-solves toward a moving target, then a detour
    arms        compiled arms kept per process (scenes per chain), the start pose's angles
    loop        the control loop: setpoints in stretches, recorded frames, the settle rule
    plan        certified collision-free joint-space paths: RRT-Connect, budget (numpy)
    clearance   configurations' gaps and segment certificates (numpy)
    motion      quintic ramps, rest-to-rest schedules, the moving target (numpy)
    servo       feedforward setpoints: the servos follow the planned motion
    arm         setpoints, stepping, MuJoCo warnings
    stretch     control periods in one mujoco.rollout   sensors    what a trial reads per step
    contacts    contact events
    scene       MjSpec scenes, the shipped MJCF          index      names and geom roles
    params      every number of the models (numpy)      setpoints  joint positions <-> angles
    limits      the model's joint limits as solvers take them, poses clipped into them
    result      TrialResult (plain data)

It may import :mod:`bezier_ik`, numpy, MuJoCo and ``sim._checks``; nothing in it imports
``sim.render``, ``sim.gym``, ``sim.studies``, ``sim.reports`` or ``sim.commands``.
"""
