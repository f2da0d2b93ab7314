"""Contact events: which link pair touched or came close, when, for how long, how deep.

Geoms have no contact margin (:mod:`sim.pipeline.params`), so MuJoCo makes a contact, and a
force, only where geoms touch. :class:`ContactLog` follows each link pair over time: one
interval in which a pair stays within ``near_gap`` of touching is one :class:`Contact` event,
with its start time, duration and deepest penetration. Touching is read from MuJoCo's contact
list after every physics step (:meth:`ContactLog.touching`); closeness without touching is
measured with ``mj_geomDistance`` (link-obstacle for enabled obstacles, link-floor, and links
that do not share a joint) once per :meth:`ContactLog.sample`, so a near miss is sampled at the
caller's control period (a graze shorter than that, which never touches, can go unseen) and an
event ends at the first sample that finds the pair neither touching nor near. Pairs are
classified by :class:`sim.pipeline.index.SceneIndex` as ``"obstacle"``, ``"floor"`` or ``"self"``
(adjacent links, which share a joint, never count).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np

from .index import FLOOR, OBSTACLE, SceneIndex

__all__ = ["Contact", "ContactLog"]


@dataclass(frozen=True)
class Contact:
    """One contact event: one geom pair, close or touching for an interval of time.

    Attributes:
        time: Simulated time the pair was first seen touching or within the near-miss gap [s].
        kind: ``"obstacle"``, ``"floor"`` or ``"self"``.
        geoms: Names of the two geoms, link first.
        depth: Deepest penetration over the event [link units]; negative when the pair never
            touched (then ``-depth`` is its closest gap).
        duration: How long the pair stayed within the gap, between the first and last time it
            was seen there [s].
    """

    time: float
    kind: str
    geoms: tuple[str, str]
    depth: float
    duration: float = 0.0


class _Event:
    __slots__ = ("depth", "first", "kind", "last", "pair")

    def __init__(self, pair: tuple[str, str], kind: str, time: float, depth: float) -> None:
        self.pair, self.kind, self.first, self.last, self.depth = pair, kind, time, time, depth

    def close(self) -> Contact:
        return Contact(self.first, self.kind, self.pair, self.depth, self.last - self.first)


def near_pairs(model: mujoco.MjModel, index: SceneIndex) -> np.ndarray:
    """Geom pairs (P, 2) whose distance the log measures, each (link, other).

    Link-obstacle, link-floor, and links on bodies that are not parent and child (MuJoCo never
    collides those).
    """
    links = index.link_geoms.tolist()
    others = np.flatnonzero((index.role == FLOOR) | (index.role == OBSTACLE)).tolist()
    pairs = [(a, b) for a in links for b in others]
    parent = model.body_parentid
    for i, a in enumerate(links):
        for b in links[i + 1 :]:
            ba, bb = model.geom_bodyid[a], model.geom_bodyid[b]
            if ba != bb and parent[ba] != bb and parent[bb] != ba:
                pairs.append((min(a, b), max(a, b)))
    return np.array(pairs, dtype=int).reshape(-1, 2)


class ContactLog:
    """Contact events of one simulation, built from MuJoCo's contacts and geom distances.

    Args:
        model: The scene.
        index: Its :class:`SceneIndex`.
        near_gap: Distance within which a pair counts as a near miss [link units], >= 0.
    """

    def __init__(self, model: mujoco.MjModel, index: SceneIndex, near_gap: float) -> None:
        self.model = model
        self.index = index
        self.near_gap = float(near_gap)
        self._pairs = near_pairs(model, index)
        self._pair_list = [tuple(p) for p in self._pairs.tolist()]
        self.clear()

    def clear(self) -> None:
        """Forget every event."""
        self._active: dict[tuple[int, int], _Event] = {}
        self._closed: list[Contact] = []
        self._seen: set[tuple[int, int]] = set()

    def near(self, data: mujoco.MjData) -> list[tuple[tuple[int, int], float]]:
        """Pairs closer than ``near_gap`` at the current kinematics, with signed distances.

        Every enabled pair is measured: for a scene's few pairs, ``mj_geomDistance`` on each
        costs less than a numpy bounding-sphere filter before it (a quarter, on the paper's
        arm).

        Returns:
            ``((link geom, other geom), distance [link units])`` per pair, negative if touching.
        """
        model, gap = self.model, self.near_gap
        # Python ints: a handful of pairs. Disabled obstacle slots have contype 0.
        ct, ca = model.geom_contype.tolist(), model.geom_conaffinity.tolist()
        out = []
        for pair in self._pair_list:
            a, b = pair
            if ct[a] & ca[b] or ct[b] & ca[a]:
                dist = mujoco.mj_geomDistance(model, data, a, b, gap, None)
                if dist < gap:
                    out.append((pair, float(dist)))
        return out

    def _open(self, pair: tuple[int, int], kind: str, time: float, depth: float) -> None:
        self._seen.add(pair)
        event = self._active.get(pair)
        if event is None:
            names = (self.index.names[pair[0]], self.index.names[pair[1]])
            self._active[pair] = _Event(names, kind, time, depth)
        else:
            event.last = max(event.last, time)
            event.depth = max(event.depth, depth)

    def touching(self, data: mujoco.MjData, time: float) -> None:
        """Log the link pairs in MuJoCo's contact list at ``time`` [s]."""
        for when, pair, depth in self.touches(data, time):
            self._open(pair, self._kind(pair), when, depth)

    def touches(
        self, data: mujoco.MjData, time: float
    ) -> list[tuple[float, tuple[int, int], float]]:
        """The link pairs in MuJoCo's contact list: ``(time, (link, other), depth)`` each."""
        if not data.ncon:
            return []
        out = []
        for (g1, g2), dist in zip(
            data.contact.geom.tolist(), data.contact.dist.tolist(), strict=True
        ):
            if dist >= self.near_gap and dist >= 0:
                continue
            found = self.index.kind(g1, g2)
            if found is not None:
                out.append((time, found[1], -dist))
        return out

    def sample(self, data: mujoco.MjData, time: float) -> None:
        """Sample near pairs at the current kinematics; end events not seen since the last one."""
        self.period((), time, self.near(data))

    def period(
        self,
        touches: Iterable[tuple[float, tuple[int, int], float]],
        time: float,
        near: Iterable[tuple[tuple[int, int], float]],
    ) -> None:
        """Log one control period at once: what touched at its steps, what was near at its end.

        The same events as :meth:`touching` at each step and :meth:`sample` at the end.

        Args:
            touches: ``(time [s], (link geom, other geom), depth [link units])`` of every pair
                in MuJoCo's contact list at each physics step, in time order.
            time: End of the period [s].
            near: ``((link geom, other geom), distance [link units])`` of the pairs closer
                than ``near_gap`` at the end of the period, as :meth:`near` gives them.
        """
        for when, pair, depth in touches:
            self._open(pair, self._kind(pair), when, depth)
        for pair, dist in near:
            self._open(pair, self._kind(pair), time, -dist)
        for pair in [p for p in self._active if p not in self._seen]:
            self._closed.append(self._active.pop(pair).close())
        self._seen = set()

    @property
    def active(self) -> bool:
        """Whether an event is ongoing (a period with nothing seen would end it)."""
        return bool(self._active)

    def _kind(self, pair: tuple[int, int]) -> str:
        found = self.index.kind(*pair)
        return found[0] if found is not None else "self"

    def events(self) -> tuple[Contact, ...]:
        """Every event so far (closed and ongoing), in order of start time."""
        events = self._closed + [e.close() for e in self._active.values()]
        return tuple(sorted(events, key=lambda c: (c.time, c.geoms)))

    def current(self, data: mujoco.MjData, time: float) -> tuple[Contact, ...]:
        """Pairs touching or within ``near_gap`` at the current kinematics (duration 0)."""
        out = []
        for pair, dist in self.near(data):
            names = (self.index.names[pair[0]], self.index.names[pair[1]])
            out.append(Contact(time, self._kind(pair), names, -dist))
        return tuple(out)
