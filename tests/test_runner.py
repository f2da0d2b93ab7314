"""The process pool: results as they finish, raising items, workers that die; run_trials."""

import multiprocessing
import signal
import threading
import time

import pytest
from pool_helpers import die_on, fail_on_three, nap_after_marking, square

from sim.pipeline.runner import DIED, ProcessPool, run_trials


def collect(pool, fn, items, *args):
    return {k: (kind, value) for k, kind, value in pool.imap(fn, items, *args)}


@pytest.mark.parametrize("processes", [1, 2])
def test_every_item_comes_back_once_with_its_index(processes):
    with ProcessPool(processes) as pool:
        out = collect(pool, square, list(range(7)))
    assert out == {k: ("ok", k * k) for k in range(7)}


def test_a_raising_item_is_reported_and_the_others_finish():
    with ProcessPool(2) as pool:
        out = collect(pool, fail_on_three, list(range(6)))
    assert out[3][0] == "raised" and isinstance(out[3][1], ValueError)
    assert {k: v for k, v in out.items() if k != 3} == {k: ("ok", k) for k in range(6) if k != 3}


def test_ctrl_c_delivered_to_another_thread_still_stops_the_wait(tmp_path):
    # The kernel may hand a process's SIGINT to any thread; Python runs the handler only in the
    # main thread, which must therefore not sleep in a lock with no timeout. The Ctrl-C comes
    # once an item runs (the parent then waits), however long the workers took to start.
    sent = []

    def ctrl_c_elsewhere() -> None:
        deadline = time.monotonic() + 120.0
        while not any(tmp_path.iterdir()) and time.monotonic() < deadline:
            time.sleep(0.05)
        sent.append(time.monotonic())
        signal.pthread_kill(threading.get_ident(), signal.SIGINT)  # this thread

    naps = 20.0  # each item's length [s]: far beyond the interrupt
    yielded = []
    with ProcessPool(2) as pool:
        thread = threading.Thread(target=ctrl_c_elsewhere)
        thread.start()
        with pytest.raises(KeyboardInterrupt):
            for item in pool.imap(nap_after_marking, [0, 1], str(tmp_path), naps):
                yielded.append(item)
        stopped = time.monotonic()
        thread.join()
    # An order, not a speed: the wait ended while both items still ran, not once they ended.
    assert yielded == [] and stopped - sent[0] < naps / 2
    assert multiprocessing.active_children() == []  # the workers of the running items ended


def test_closing_a_pool_with_items_running_ends_their_workers():
    with ProcessPool(2) as pool:
        for _ in pool.imap(time.sleep, [0.0, 30.0, 30.0]):
            break  # the caller stops early (as after a raising trial): two items still run
        assert len(multiprocessing.active_children()) >= 2
    assert multiprocessing.active_children() == []


def test_a_worker_killed_by_its_item_loses_only_that_item_after_one_retry():
    items = list(range(8))
    with ProcessPool(2) as pool:
        out = collect(pool, die_on, items, {5}, None, 0.3)
    assert out[5][0] == DIED and "died 2 times" in out[5][1]
    assert {k: v for k, v in out.items() if k != 5} == {k: ("ok", k) for k in items if k != 5}


def test_an_item_whose_worker_died_once_succeeds_on_its_retry(tmp_path):
    items = list(range(6))
    with ProcessPool(2) as pool:
        out = collect(pool, die_on, items, {4}, str(tmp_path))
    assert out == {k: ("ok", k) for k in items}
    assert [p.name for p in tmp_path.iterdir()] == ["died-4"]


def test_run_trials_rejects_zero_processes():
    with pytest.raises(ValueError, match="processes"):
        run_trials([{"target": (3.0, 2.0)}], processes=0)
