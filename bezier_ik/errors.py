"""One exception hierarchy for every bad input the library rejects.

Every exception is a :class:`BezierIKError`, which is also a :class:`ValueError`, and keeps
the offending value as an attribute so that callers can inspect it. Unreachable or blocked
targets are *not* errors: solvers report them as a :class:`~bezier_ik.Status`.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "BezierIKError",
    "InvalidChainError",
    "InvalidObstacleError",
    "InvalidOptionError",
    "InvalidTargetError",
]


class BezierIKError(ValueError):
    """Root of all errors raised by ``bezier_ik``.

    Subclasses keep the offending values as attributes; ``__reduce__`` passes them back to
    the constructor, so that errors pickle (they cross process boundaries in parallel runs).
    """

    _fields: tuple[str, ...] = ()

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return type(self), (str(self), *(getattr(self, f) for f in self._fields))


class InvalidChainError(BezierIKError):
    """The joint positions do not describe a valid planar chain.

    Attributes:
        value: The offending input, as given.
    """

    _fields = ("value",)

    def __init__(self, message: str, value: Any = None) -> None:
        super().__init__(message)
        self.value = value


class InvalidTargetError(BezierIKError):
    """The target is not a finite 2-D point.

    Attributes:
        value: The offending input, as given.
    """

    _fields = ("value",)

    def __init__(self, message: str, value: Any = None) -> None:
        super().__init__(message)
        self.value = value


class InvalidObstacleError(BezierIKError):
    """An obstacle is malformed (wrong shape, NaN/inf, negative radius).

    Attributes:
        value: The offending input, as given.
    """

    _fields = ("value",)

    def __init__(self, message: str, value: Any = None) -> None:
        super().__init__(message)
        self.value = value


class InvalidOptionError(BezierIKError):
    """A solver option is unknown or out of range.

    Attributes:
        name: The option's name.
        value: The value given.
        valid: A description of what is accepted.
    """

    _fields = ("name", "value", "valid")

    def __init__(self, message: str, name: str, value: Any = None, valid: Any = None) -> None:
        super().__init__(message)
        self.name = name
        self.value = value
        self.valid = valid
