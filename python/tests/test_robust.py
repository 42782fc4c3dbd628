"""No Rust panic reaches Python; long runs and campaigns release the GIL;
Ctrl-C raises KeyboardInterrupt within 0.5 s during run and mc."""

from __future__ import annotations

import _thread
import signal
import threading
import time

import pytest

import auvtrack as at


def test_an_internal_error_becomes_a_python_exception():
    with pytest.raises(RuntimeError, match="internal error in auvtrack.*test hook"):
        at._core._internal_error()
    # The interpreter and the module still work afterwards.
    assert at.run("paper", controller="adrc", decimation=1000).end == "finished"


class Counter(threading.Thread):
    def __init__(self):
        super().__init__(daemon=True)
        self.n = 0
        self.stop = False

    def run(self):
        while not self.stop:
            self.n += 1


def _progress_during(call):
    counter = Counter()
    counter.start()
    time.sleep(0.05)
    before = counter.n
    t0 = time.perf_counter()
    call()
    wall = time.perf_counter() - t0
    during = counter.n - before
    counter.stop = True
    counter.join()
    return during, wall


def test_run_releases_the_gil():
    sc = at.Scenario.builtin("paper").with_values({"simulation.duration": 600.0})
    during, wall = _progress_during(lambda: at.run(sc, controller="both", decimation=100))
    assert wall > 0.05
    assert during > 1000, f"the other thread counted {during} in {wall:.2f} s"


def test_mc_releases_the_gil():
    during, wall = _progress_during(lambda: at.mc("paper-mc", runs=4, seed=1))
    assert during > 1000, f"the other thread counted {during} in {wall:.2f} s"


def _interrupt_after(delay: float, how: str):
    sent = {}
    main = threading.main_thread().ident

    def fire():
        sent["t"] = time.perf_counter()
        if how == "interrupt_main":
            _thread.interrupt_main()
        else:
            signal.pthread_kill(main, signal.SIGINT)

    timer = threading.Timer(delay, fire)
    timer.start()
    return sent, timer


LONG = {"simulation.duration": 100000.0}


@pytest.mark.parametrize("how", ["interrupt_main", "pthread_kill"])
def test_ctrl_c_stops_a_run(how):
    sc = at.Scenario.builtin("paper").with_values(LONG)
    sent, timer = _interrupt_after(0.3, how)
    with pytest.raises(KeyboardInterrupt):
        at.run(sc, controller="adrc", decimation=10000)
    caught = time.perf_counter()
    timer.join()
    assert caught - sent["t"] < 0.5, f"{caught - sent['t']:.3f} s"


@pytest.mark.parametrize("how", ["interrupt_main", "pthread_kill"])
def test_ctrl_c_stops_a_campaign(how):
    sent, timer = _interrupt_after(0.3, how)
    with pytest.raises(KeyboardInterrupt):
        at.mc("paper-mc", runs=100000, seed=1)
    caught = time.perf_counter()
    timer.join()
    assert caught - sent["t"] < 0.5, f"{caught - sent['t']:.3f} s"
