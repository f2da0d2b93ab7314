"""The gymnasium layer: the ``BezierIK/PlanarArmReach-v0`` environment and solver policies.

Modules: ``env`` (:class:`~sim.gym.env.PlanarArmReachEnv`, registered on ``import sim``; its
episode distribution is :class:`sim.problems.EpisodeSampler`) and ``policy``
(:class:`~sim.gym.policy.SolverPolicy`: any solver of ``bezier_ik.SOLVERS`` as a policy).

It may import :mod:`sim.pipeline`, :mod:`sim.problems`, :mod:`bezier_ik`, gymnasium and MuJoCo;
it never imports ``sim.studies``, ``sim.reports`` or ``sim.commands``.
"""

ENV_ID = "BezierIK/PlanarArmReach-v0"
"""The environment's gymnasium id (registered by ``import sim``)."""
