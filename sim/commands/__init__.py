"""Subcommands of the ``bezier-ik`` command line, one module each.

Each module defines ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``,
and imports MuJoCo only inside ``run`` where it needs it.
"""
