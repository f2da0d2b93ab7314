import pickle

import pytest

from bezier_ik import solve
from bezier_ik.errors import (
    BezierIKError,
    InvalidChainError,
    InvalidObstacleError,
    InvalidOptionError,
    InvalidTargetError,
)


@pytest.mark.parametrize(
    "error",
    [
        InvalidChainError("joints: expected (m, 2)", [1, 2]),
        InvalidTargetError("target: expected (2,)", (1, 2, 3)),
        InvalidObstacleError("Capsule.radius: expected >= 0", -1.0),
        InvalidOptionError("bezier: unknown option 'x'", "x", 3, ("tol",)),
    ],
)
def test_errors_survive_pickling_with_message_and_attributes(error):
    # Parallel trial runs send errors between processes; an error that cannot be unpickled
    # hangs multiprocessing's result handler.
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is type(error)
    assert str(copy) == str(error)
    for name in ("value", "name", "valid"):
        assert getattr(copy, name, None) == getattr(error, name, None)


def test_every_error_is_a_value_error_from_one_root():
    with pytest.raises(BezierIKError) as info:
        solve([(0, 0), (0, 1)], (1, 1), tol=-1.0)
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, InvalidOptionError)
