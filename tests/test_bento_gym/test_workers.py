"""Local worker pool: dead workers are retried then reported, workers die with their driver."""

import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from references.processes import gone, survivors

from bento_gym.workers import Background, run_pool


def square_or_die(x, marker):
    """x squared; x < 0 kills its worker every time, x == 0 only on the first attempt."""
    if x < 0 or (x == 0 and not os.path.exists(marker)):
        Path(marker).touch()
        os._exit(3)
    return x * x


def test_dead_workers_are_retried_then_reported(tmp_path):
    marker = str(tmp_path / "died")
    tasks = [(x, marker) for x in (1, 0, -1, 2, 3)]
    done, failed = {}, {}
    run_pool(square_or_die, tasks, 2, done.__setitem__, failed.__setitem__, retries=2)
    assert done == {0: 1, 1: 0, 3: 4, 4: 9}  # task 1 died once, then passed on its retry
    assert list(failed) == [2]
    assert "died 3 times" in failed[2] and "exit 3" in failed[2]


def test_a_callback_error_stops_the_workers():
    def boom(i, result):
        raise RuntimeError("callback")

    with pytest.raises(RuntimeError, match="callback"):
        run_pool(square_or_die, [(1, "x"), (2, "x")], 2, boom, lambda i, m: None)
    assert multiprocessing.active_children() == []


def timed_sleep(seconds):
    """(start, end) wall-clock times of a sleep of ``seconds``."""
    start = time.time()
    time.sleep(seconds)
    return start, time.time()


def test_a_task_waits_until_it_is_ready():
    # Tasks 2 and 3 may start only once task 0 is done; task 1 fills the other worker.
    done = {}
    ready = lambda i: i < 2 or 0 in done  # noqa: E731
    tasks = [(0.6,), (0.1,), (0.0,), (0.0,)]
    run_pool(timed_sleep, tasks, 2, done.__setitem__, lambda i, m: None, ready=ready)
    assert sorted(done) == [0, 1, 2, 3]
    assert done[1][0] < done[0][1]  # ran beside task 0
    assert min(done[2][0], done[3][0]) >= done[0][1]  # waited for it, with a worker idle


def test_a_task_waits_for_readiness_even_with_every_worker_idle():
    opens = time.time() + 0.3  # nothing is ready before, and nothing runs meanwhile
    done = {}
    run_pool(
        timed_sleep,
        [(0.0,), (0.0,)],
        2,
        done.__setitem__,
        print,
        ready=lambda i: time.time() >= opens,
    )
    assert sorted(done) == [0, 1]
    assert min(start for start, _ in done.values()) >= opens


def test_background_tasks_run_while_the_caller_works(tmp_path):
    background = Background(timed_sleep, [(1.0,), (0.0,)])
    try:
        started = time.time()
        while not background.done(1):
            time.sleep(0.01)
        assert not background.done(0)  # still sleeping: it runs beside the caller
        while not background.done(0):
            time.sleep(0.01)
        assert time.time() - started >= 0.8
    finally:
        background.stop()
    assert multiprocessing.active_children() == []


DRIVER = """
import os, sys, time
from bento_gym.workers import run_pool

def sleeper(directory, i):
    open(os.path.join(directory, str(os.getpid())), "w").close()
    time.sleep(60)

run_pool(sleeper, [(sys.argv[1], i) for i in range(3)], 3, print, print)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_9_of_the_driver_leaves_no_worker(tmp_path):
    script = tmp_path / "driver.py"
    script.write_text(DRIVER)
    (tmp_path / "pids").mkdir()
    driver = subprocess.Popen([sys.executable, str(script), str(tmp_path / "pids")])
    deadline = time.monotonic() + 30
    while len(list((tmp_path / "pids").iterdir())) < 3:
        assert time.monotonic() < deadline, "workers did not start"
        assert driver.poll() is None
        time.sleep(0.05)
    pids = [int(p.name) for p in (tmp_path / "pids").iterdir()]
    assert all(not gone(pid) for pid in pids)
    os.kill(driver.pid, signal.SIGKILL)
    driver.wait()
    assert not survivors(pids)
