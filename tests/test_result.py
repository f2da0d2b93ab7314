"""A trial's verdict: success, or the first thing that failed, in the documented order."""

from __future__ import annotations

import math

import pytest
from fake_results import contact, trial_result

from bezier_ik.result import Status
from sim.pipeline.result import OUTCOMES, REACH_TOLERANCE

# Each failure alone, in the order OUTCOMES lists them.
FAILURES = {
    "no_valid_pose": {"status": Status.BLOCKED},
    "out_of_range": {"out_of_range": (3,)},
    "no_free_path": {"path_certified": -math.inf},
    "collided": {"collided": True, "contacts": (contact(),)},
    "not_settled": {"settled": False, "settle_time": math.nan},
    "missed": {"reach_error": 2 * REACH_TOLERANCE},
}


def test_a_trial_with_nothing_wrong_is_a_success():
    assert trial_result().outcome == "success"
    assert trial_result(reach_error=REACH_TOLERANCE).outcome == "success"


@pytest.mark.parametrize("outcome", list(FAILURES))
def test_each_failure_alone_is_its_own_outcome(outcome):
    assert trial_result(**FAILURES[outcome]).outcome == outcome


@pytest.mark.parametrize("outcome", list(FAILURES))
def test_the_first_failure_in_order_wins(outcome):
    later = [name for name in OUTCOMES[OUTCOMES.index(outcome) :] if name in FAILURES]
    fields = {}
    for name in reversed(later):
        fields |= FAILURES[name]
    assert trial_result(**fields).outcome == outcome


def test_outcomes_are_listed_in_verdict_order():
    assert OUTCOMES == ("success", *FAILURES)


def test_paths_without_a_clearance_pass_and_a_nan_reach_error_is_a_miss():
    assert trial_result(path_certified=math.nan).outcome == "success"  # track and step
    # The certificate decides, not the sampled estimate.
    assert trial_result(path_clearance=-0.01, path_certified=0.01).outcome == "success"
    assert trial_result(reach_error=math.nan).outcome == "missed"


def test_status_is_the_final_solves_status_as_text():
    assert trial_result(status=Status.UNREACHABLE).status == "unreachable"
