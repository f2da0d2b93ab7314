"""The gymnasium layer: the ``BezierIK/PlanarArmReach-v0`` environment and solver policies.

Modules: ``env`` (:class:`~sim.gym.env.PlanarArmReachEnv`, registered on ``import sim``; its
episode distribution is :class:`sim.problems.EpisodeSampler`), ``reward`` (its reward terms and
collision penalty), ``model`` (its MuJoCo model: compiled, or an MJCF file, checked; render
settings; the default camera), ``arguments`` (its argument checks), ``policy``
(:class:`~sim.gym.policy.SolverPolicy`: any solver of ``bezier_ik.SOLVERS`` as a policy),
``baselines`` (scripted policies and a rollout helper) and ``vector`` (vector envs, spawned).

It may import :mod:`sim.pipeline`, :mod:`sim.problems`, :mod:`bezier_ik`, gymnasium and MuJoCo;
it never imports ``sim.studies``, ``sim.reports`` or ``sim.commands``. This file imports none of
them, so that ``import sim`` stays light.
"""

ENV_ID = "BezierIK/PlanarArmReach-v0"
"""The environment's gymnasium id (registered by ``import sim``)."""

MAX_EPISODE_STEPS = 200
"""Episode length ``gymnasium.make`` gives the env (``TimeLimit``), and its default ``horizon``."""

REWARD_THRESHOLD = -200.0
"""Mean return at which the task counts as solved (``EnvSpec.reward_threshold``): over 100 seeded
episodes ``SolverPolicy("bezier", "plan", env=env)`` scores -113 (2 collide, where no certified
path was found), holding still -767."""
