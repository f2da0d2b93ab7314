"""A sweep, described once: solvers x problem sets x motions x option sets, seeded.

A sweep runs every solver, motion and option set on every problem of its **target sets**
(obstacle-free targets on the paper's arm) and of its **scene sets** (each scene brings its
start pose, target and obstacles), for each seed:

| factor    | values                                              | default         |
|-----------|-----------------------------------------------------|-----------------|
| solvers   | names in :data:`bezier_ik.SOLVERS`                  | ``["bezier"]``  |
| targets   | ``"paper"`` (its nine), ``"random:N"``              | ``["paper"]``   |
| scenes    | ``"paper-obstacles"`` (Fig. 10), ``"random:N"``     | ``[]``          |
| motions   | ``"interpolate"``, ``"track"``, ``"step"``          | ``["interpolate"]`` |
| options   | tables of solver / ``run_trial`` keywords           | ``[{}]``        |
| seeds     | integers (the random sets' seed)                    | ``[0]``         |

It is read from a small TOML file (:meth:`Sweep.from_toml`, keys as above; ``seed = 0`` is
short for ``seeds = [0]``) or built from the command line's one value per factor. Random sets
come from :mod:`sim.problems`, so a set's first problems do not depend on its size.

Every trial gets a stable :attr:`Trial.id`: a hash of what decides its result (solver, target,
start pose, obstacles, link radius, motion, options, and the seed for a seeded set), so the same
trial has the same id in every run, sweep and executor. A set that the seed does not change
(``paper``, ``paper-obstacles``) is run once whatever the seeds; a trial listed twice is run once.
"""

from __future__ import annotations

import hashlib
import json
import re
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bezier_ik.scenes import PAPER_JOINTS, PAPER_LINK_RADIUS, PAPER_OBSTACLE_SCENES, PAPER_TARGETS

from ..problems import trial_scenes, trial_targets
from ..records import jsonable

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover (Python 3.10: the tomli backport, a dependency there)
    import tomli as tomllib

__all__ = ["FACTORS", "MOTIONS", "Sweep", "SweepError", "Trial", "trial_id"]

MOTIONS = ("interpolate", "track", "step")
"""The motions a trial can use (:data:`sim.pipeline.trial.MOTIONS`, without importing MuJoCo)."""
FACTORS = ("solver", "set", "motion", "options", "seed")
"""The factors every trial row carries, by which the report groups."""
_KEYS = ("solvers", "targets", "scenes", "motions", "options", "seeds", "seed")


class SweepError(ValueError):
    """A sweep description that cannot be run; the message names the key and what was wrong."""


@dataclass(frozen=True)
class Trial:
    """One trial of a sweep: its id, its label, its factors and the keywords of ``run_trial``.

    Attributes:
        id: Stable identifier from the trial's spec (16 hex digits).
        name: Label for reports and clips (the problem's name, plus the factors that vary).
        factors: ``solver``, ``set``, ``motion``, ``options`` (a label) and ``seed``.
        spec: Keywords of :func:`sim.pipeline.trial.run_trial`, ``target`` included.
        scene: Whether the problem comes from a scene set (it has obstacles).
    """

    id: str
    name: str
    factors: Mapping[str, Any]
    spec: Mapping[str, Any]
    scene: bool = False


def trial_id(spec: Mapping[str, Any], seed: int | None) -> str:
    """The stable id of a trial spec: what decides its result, hashed (``name`` is not).

    Args:
        spec: Keywords of ``run_trial`` (``target``, ``joints``, ``obstacles``, ...).
        seed: The seed the problem was drawn with; ``None`` for a set the seed does not change.
    """
    identity = {k: v for k, v in spec.items() if k != "name"}
    identity["seed"] = seed
    text = json.dumps(jsonable(identity), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _set_name(text: Any, kinds: Sequence[str], key: str) -> str:
    pattern = "|".join(re.escape(k) for k in kinds) + r"|random:(\d+)"
    match = re.fullmatch(pattern, text) if isinstance(text, str) else None
    if not match or (match[1] is not None and int(match[1]) < 1):
        expected = ", ".join(f"'{k}'" for k in kinds)
        raise SweepError(f"{key}: expected {expected} or 'random:N' (N >= 1), got {text!r}")
    return text


def _strings(value: Any, key: str, allowed: Sequence[str] | None = None) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, list | tuple):
        raise SweepError(f"{key}: expected a list, got {value!r}")
    for item in value:
        if allowed is not None and item not in allowed:
            raise SweepError(f"{key}: expected items among {', '.join(allowed)}, got {item!r}")
        if not isinstance(item, str):
            raise SweepError(f"{key}: expected strings, got {item!r}")
    return tuple(value)


_RESERVED = ("target", "joints", "obstacles", "solver", "motion", "name")


def _option_sets(value: Any) -> tuple[dict[str, Any], ...]:
    if not isinstance(value, list | tuple) or not value:
        raise SweepError(f"options: expected a non-empty list of tables, got {value!r}")
    out = []
    for item in value:
        if not isinstance(item, Mapping):
            raise SweepError(f"options: expected tables of NAME = VALUE, got {item!r}")
        for name, option in item.items():
            if name in _RESERVED:
                raise SweepError(
                    f"options: {name!r} is a factor or part of the problem, not an option "
                    f"(reserved: {', '.join(_RESERVED)})"
                )
            if not str(name).isidentifier() or not isinstance(option, bool | int | float | str):
                raise SweepError(
                    f"options: expected NAME = number, boolean or string, got {name} = {option!r}"
                )
        out.append(dict(item))
    return tuple(out)


def _seeds(data: Mapping[str, Any]) -> tuple[int, ...]:
    if "seed" in data and "seeds" in data:
        raise SweepError("seed, seeds: expected one of them, got both")
    value = [data["seed"]] if "seed" in data else data.get("seeds", [0])
    if not isinstance(value, list) or not value:
        raise SweepError(f"seeds: expected a non-empty list of integers, got {value!r}")
    for seed in value:
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise SweepError(f"seeds: expected integers, got {seed!r}")
    return tuple(value)


def _label(options: Mapping[str, Any]) -> str:
    return ",".join(f"{k}={v}" for k, v in sorted(options.items())) or "default"


@dataclass(frozen=True)
class _Problem:
    name: str
    spec: dict[str, Any]
    seeded: bool
    scene: bool


def _problems(kind: str, name: str, seed: int) -> list[_Problem]:
    """The problems of one target set (``kind`` "targets") or scene set ("scenes")."""
    count = int(name.split(":")[1]) if name.startswith("random:") else 0
    if kind == "targets":
        points = PAPER_TARGETS if not count else trial_targets(seed, count)
        out = []
        for k, point in enumerate(points):
            target = tuple(float(v) for v in point)
            label = "target-" + "-".join(f"{v:g}" for v in target).replace("--", "-m")
            spec = {"target": target, "joints": PAPER_JOINTS, "link_radius": PAPER_LINK_RADIUS}
            out.append(
                _Problem(label if not count else f"random-target-{k:03d}", spec, bool(count), False)
            )
        return out
    cases = (
        [(s.name, s) for s in PAPER_OBSTACLE_SCENES]
        if not count
        else [(f"random-scene-{k:03d}", s) for k, s in enumerate(trial_scenes(seed, count))]
    )
    return [
        _Problem(
            label,
            {
                "target": tuple(float(v) for v in s.target),
                "joints": s.joints,
                "obstacles": tuple(s.obstacles),
                "link_radius": s.link_radius,
            },
            bool(count),
            True,
        )
        for label, s in cases
    ]


@dataclass(frozen=True)
class Sweep:
    """A sweep: the values of each factor (module doc). Validated on construction.

    Raises:
        SweepError: An unknown solver, motion or set name, or a malformed option set or seed.
    """

    solvers: tuple[str, ...] = ("bezier",)
    targets: tuple[str, ...] = ("paper",)
    scenes: tuple[str, ...] = ()
    motions: tuple[str, ...] = ("interpolate",)
    options: tuple[Mapping[str, Any], ...] = field(default_factory=lambda: ({},))
    seeds: tuple[int, ...] = (0,)

    def __post_init__(self) -> None:
        from bezier_ik import SOLVERS  # noqa: PLC0415 (numpy only)

        solvers = _strings(self.solvers, "solvers", tuple(SOLVERS))
        targets = tuple(
            _set_name(t, ("paper",), "targets") for t in _strings(self.targets, "targets")
        )
        scenes = tuple(
            _set_name(s, ("paper-obstacles",), "scenes") for s in _strings(self.scenes, "scenes")
        )
        if not solvers or not self.motions or not (targets or scenes):
            raise SweepError(
                "sweep: expected at least one solver, one motion and one target or scene set, "
                f"got solvers {list(solvers)}, motions {list(self.motions)}, targets "
                f"{list(targets)}, scenes {list(scenes)}"
            )
        object.__setattr__(self, "solvers", solvers)
        object.__setattr__(self, "targets", targets)
        object.__setattr__(self, "scenes", scenes)
        object.__setattr__(self, "motions", _strings(self.motions, "motions", MOTIONS))
        object.__setattr__(self, "options", _option_sets(list(self.options)))
        object.__setattr__(self, "seeds", _seeds({"seeds": list(self.seeds)}))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> Sweep:
        """A sweep from a mapping of the factors (as a TOML file holds them).

        Raises:
            SweepError: Unknown keys, or bad values (:class:`Sweep`).
        """
        unknown = sorted(set(data) - set(_KEYS))
        if unknown:
            raise SweepError(f"{unknown[0]}: unknown key; expected keys among {', '.join(_KEYS)}")
        fields_ = {
            k: data[k] for k in ("solvers", "targets", "scenes", "motions", "options") if k in data
        }
        return cls(**fields_, seeds=_seeds(data))

    @classmethod
    def from_toml(cls, path: str | Path) -> Sweep:
        """A sweep from a TOML file.

        Raises:
            SweepError: The file is missing or not TOML, or its sweep is bad; the message starts
                with the file's path.
        """
        try:
            data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
            return cls.from_mapping(data)
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, SweepError) as exc:
            raise SweepError(f"{path}: {exc}") from exc

    def describe(self) -> dict[str, Any]:
        """The sweep as plain data (its factors)."""
        return {
            "solvers": list(self.solvers),
            "targets": list(self.targets),
            "scenes": list(self.scenes),
            "motions": list(self.motions),
            "options": [dict(o) for o in self.options],
            "seeds": list(self.seeds),
        }

    def trials(self) -> list[Trial]:
        """Every trial of the sweep, in order (seed, set, problem, solver, motion, options)."""
        varying = [
            name
            for name, values in (
                ("solver", self.solvers),
                ("motion", self.motions),
                ("options", self.options),
                ("seed", self.seeds),
            )
            if len(values) > 1
        ]
        out: list[Trial] = []
        seen: set[str] = set()
        sets = [("targets", t) for t in self.targets] + [("scenes", s) for s in self.scenes]
        for seed in self.seeds:
            for kind, set_name in sets:
                for problem in _problems(kind, set_name, seed):
                    out.extend(self._variants(problem, f"{kind}:{set_name}", seed, varying, seen))
        return out

    def _variants(
        self, problem: _Problem, set_label: str, seed: int, varying: list[str], seen: set[str]
    ) -> Iterable[Trial]:
        for solver in self.solvers:
            for motion in self.motions:
                for k, options in enumerate(self.options):
                    spec = {**problem.spec, "solver": solver, "motion": motion, **options}
                    tid = trial_id(spec, seed if problem.seeded else None)
                    if tid in seen:
                        continue
                    seen.add(tid)
                    parts = {
                        "solver": solver,
                        "motion": motion,
                        "options": f"o{k}",
                        "seed": f"s{seed}",
                    }
                    name = "-".join([problem.name, *(parts[v] for v in varying)])
                    factors = {
                        "solver": solver,
                        "set": set_label,
                        "motion": motion,
                        "options": _label(options),
                        "seed": seed if problem.seeded else None,
                    }
                    yield Trial(tid, name, factors, {**spec, "name": name}, problem.scene)
