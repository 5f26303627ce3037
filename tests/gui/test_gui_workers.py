"""The one worker protocol: jobs run off the GUI thread in order, progress arrives on the GUI
thread, and every job ends with exactly one of finished, failed or cancelled."""

from __future__ import annotations

import os
import threading

import pytest

from mocap_studio.core.errors import MocapInputError
from support.gui_support import require_display

pytestmark = pytest.mark.gui


@pytest.fixture
def runner(qtbot):
    require_display()
    from mocap_studio.gui.workers import JobRunner

    jobs = JobRunner("test-jobs")
    answers = []
    jobs.finished.connect(lambda job: answers.append(("finished", job, threading.get_ident())))
    jobs.failed.connect(lambda job, message, details: answers.append(("failed", job, message, details)))
    jobs.cancelled.connect(lambda job: answers.append(("cancelled", job)))
    jobs.answers = answers
    yield jobs
    jobs.shutdown()


def wait_answers(qtbot, runner, count):
    qtbot.waitUntil(lambda: len(runner.answers) >= count, timeout=10000)
    qtbot.wait(50)  # nothing else follows
    return runner.answers


def test_jobs_run_in_order_on_one_worker_thread_and_hand_over_their_results(qtbot, runner):
    gui_thread = threading.get_ident()
    ran_on = []

    def work(value):
        def run(progress, cancel):
            ran_on.append(threading.get_ident())
            for k in range(3):
                progress(k + 1, 3, f"step {k + 1}")
            return {"value": value}

        return run

    seen = []
    runner.progress.connect(
        lambda job, done, total, message: seen.append((job, done, total, message, threading.get_ident()))
    )
    numbers = [runner.submit(work(v)) for v in ("a", "b", "c")]
    assert runner.busy
    answers = wait_answers(qtbot, runner, 3)
    assert [a[:2] for a in answers] == [("finished", n) for n in numbers]
    assert all(a[2] == gui_thread for a in answers)  # the answers arrive on the GUI thread
    assert [runner.take(n) for n in numbers] == [{"value": "a"}, {"value": "b"}, {"value": "c"}]
    assert runner.take(numbers[0]) is None  # a result is handed over once
    assert len(set(ran_on)) == 1 and ran_on[0] != gui_thread
    assert [(job, done, message) for job, done, _, message, _ in seen if job == numbers[1]] == [
        (numbers[1], 1, "step 1"),
        (numbers[1], 2, "step 2"),
        (numbers[1], 3, "step 3"),
    ]
    assert {thread for *_, thread in seen} == {gui_thread} and not runner.busy


def test_a_users_error_is_one_line_and_a_bug_comes_with_its_traceback(qtbot, runner):
    def bad_input(progress, cancel):
        raise MocapInputError("no such folder", "/data/missing")

    def bug(progress, cancel):
        return {}["missing"]

    first, second = runner.submit(bad_input), runner.submit(bug)
    answers = wait_answers(qtbot, runner, 2)
    assert answers[0] == ("failed", first, "/data/missing: no such folder", "")
    kind, job, message, details = answers[1]
    assert (kind, job, message) == ("failed", second, "KeyError: 'missing'")
    assert "Traceback" in details and "def bug" not in message
    assert runner.take(first) is None and runner.take(second) is None


def test_cancel_stops_a_running_job_and_a_queued_one_never_runs(qtbot, runner):
    started, ran = threading.Event(), []

    def long(progress, cancel):
        started.set()
        while not cancel():
            threading.Event().wait(0.005)
        raise RuntimeError("stopped")  # how a job stops when asked to

    def queued(progress, cancel):
        ran.append(True)
        return 1

    running = runner.submit(long)
    waiting = runner.submit(queued)
    assert started.wait(5)
    runner.cancel(waiting)
    runner.cancel(running)
    answers = wait_answers(qtbot, runner, 2)
    assert answers == [("cancelled", running), ("cancelled", waiting)] and ran == []
    after = runner.submit(queued)  # the thread lives on
    assert wait_answers(qtbot, runner, 3)[-1][:2] == ("finished", after) and ran == [True]


def test_a_job_that_ends_anyway_after_a_cancel_is_finished_and_cancel_all_reaches_every_job(qtbot, runner):
    gate, started = threading.Event(), threading.Event()

    def finishes(progress, cancel):
        started.set()
        gate.wait(5)
        return "done"

    one, two = runner.submit(finishes), runner.submit(finishes)
    assert started.wait(5)
    runner.cancel()  # every job not answered yet
    gate.set()
    answers = wait_answers(qtbot, runner, 2)
    assert answers[0][:2] == ("finished", one) and runner.take(one) == "done"  # it did not stop: its result counts
    assert answers[1] == ("cancelled", two)


def test_workers_yield_to_the_gui_thread(qtbot, runner):
    from mocap_studio.gui.runtime import WORKER_NICENESS

    if not hasattr(os, "getpriority"):
        pytest.skip("no per-thread priorities here")
    job = runner.submit(lambda progress, cancel: os.getpriority(os.PRIO_PROCESS, threading.get_native_id()))
    wait_answers(qtbot, runner, 1)
    assert runner.take(job) >= WORKER_NICENESS
    assert os.getpriority(os.PRIO_PROCESS, threading.get_native_id()) < WORKER_NICENESS  # the GUI thread keeps its own


def test_the_runtime_work_arounds_are_in_place_once_a_runner_exists(runner):
    import gc
    import sys

    from mocap_studio.gui import runtime

    assert not gc.isenabled()  # collections happen on the GUI thread's timer only
    assert sys.getswitchinterval() <= runtime.GUI_SWITCH_INTERVAL_S
    runtime.start()  # a second start changes nothing
    assert runtime._state["started"] and not gc.isenabled()
