"""No Rust panic reaches Python; long runs and campaigns release the GIL;
Ctrl-C raises KeyboardInterrupt during run and mc. Every assertion here is
about the order of events, none about how long anything took."""

from __future__ import annotations

import _thread
import signal
import sys
import threading
from contextlib import contextmanager

import pytest

import auvtrack as at


def test_an_internal_error_becomes_a_python_exception():
    with pytest.raises(RuntimeError, match="internal error in auvtrack.*test hook"):
        at._core._internal_error()
    # The interpreter and the module still work afterwards.
    assert at.run("paper", controller="adrc", decimation=1000).end == "finished"


@contextmanager
def _gil_handed_over_only_when_released():
    """The interpreter hands the GIL to a waiting thread only when the holder
    releases it (a blocking call, or Rust detaching): its switch interval
    (5 ms by default) is made far longer than any test, so which thread runs
    when is decided by events, never by the scheduler's timing."""
    old = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        yield
    finally:
        sys.setswitchinterval(old)


def _during(call, action=lambda running: None):
    """Call `call()` on this thread while a second thread waits to run; the
    second thread runs `action(running)` as soon as it gets the GIL
    (`running()`: whether `call` has not returned yet). Returns whether
    it got the GIL before `call()` returned, i.e. while the call had released
    it (with the GIL handed over only on release, it cannot get it in
    between: the main thread runs straight from `ready.set()` into `call`)."""
    ready = threading.Event()
    state = {"returned": False}

    def other():
        ready.wait()
        state["during"] = not state["returned"]
        action(lambda: not state["returned"])

    thread = threading.Thread(target=other, daemon=True)
    with _gil_handed_over_only_when_released():
        thread.start()
        try:
            ready.set()
            call()
        finally:
            state["returned"] = True
            thread.join()
    return state["during"]


def test_the_gil_check_tells_a_held_gil_from_a_released_one():
    # Pure Python holds the GIL throughout; a blocking sleep releases it.
    assert not _during(lambda: sum(range(3_000_000)))
    assert _during(lambda: threading.Event().wait(0.01))


def test_run_releases_the_gil():
    sc = at.Scenario.builtin("paper").with_values({"simulation.duration": 30.0})
    assert _during(lambda: at.run(sc, controller="both", decimation=100))


def test_mc_releases_the_gil():
    sc = at.Scenario.builtin("paper-mc").with_values({"simulation.duration": 30.0})
    assert _during(lambda: at.mc(sc, runs=2, seed=1))


def interrupt(how: str):
    """Ctrl-C as a terminal sends it (`pthread_kill`) or as Python raises it
    on the main thread (`interrupt_main`)."""
    if how == "interrupt_main":
        _thread.interrupt_main()
    else:
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)


LONG = {"simulation.duration": 100000.0}


def _interrupted(call, how: str):
    """Send Ctrl-C from another thread once `call` runs with the GIL
    released. Returns (sent during the call, the call raised
    KeyboardInterrupt): a call that ignored it would go on for its whole
    (long) duration and return normally."""
    raised = []

    def send(running):
        if running():
            interrupt(how)

    def guarded():
        try:
            call()
        except KeyboardInterrupt:
            raised.append(True)

    return _during(guarded, send), bool(raised)


@pytest.mark.parametrize("how", ["interrupt_main", "pthread_kill"])
def test_ctrl_c_stops_a_run(how):
    sc = at.Scenario.builtin("paper").with_values(LONG)
    assert _interrupted(lambda: at.run(sc, controller="adrc", decimation=10000), how) == (True, True)


@pytest.mark.parametrize("how", ["interrupt_main", "pthread_kill"])
def test_ctrl_c_stops_a_campaign(how):
    assert _interrupted(lambda: at.mc("paper-mc", runs=100000, seed=1), how) == (True, True)
