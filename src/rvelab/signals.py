"""The run's signal state: SIGTERM and Ctrl-C become a stop at the run's next safe point.

A ground-floor module (it imports nothing of rvelab), so that everything a run
is made of can poll it: :class:`rvelab.LammpsRVE` honours a signal before each
command (:func:`check_interrupt`), an FE² run polls :func:`interrupt_pending`
inside :func:`deferred_interrupts` to checkpoint the load step it is in first.
:func:`handled` installs the handlers for the life of one run
(:func:`rvelab.lifecycle.run_lifecycle`).
"""

import contextlib
import signal

_signalled = []  # signals received since the run began and not yet honoured
_deferring = []  # non-empty: the run stops at its own safe points (deferred_interrupts)


def _raise_interrupt(signum, frame):
    _signalled.append(signum)
    if _deferring and len(_signalled) == 1:  # the run will stop at its next safe point
        return
    raise KeyboardInterrupt


def check_interrupt():
    """Honour a signal that arrived earlier but whose KeyboardInterrupt was swallowed
    (not while interrupts are deferred: the run polls :func:`interrupt_pending` then)."""
    if _signalled and not _deferring:
        raise KeyboardInterrupt


def interrupt_pending():
    """A SIGTERM or Ctrl-C has arrived and the run has not stopped yet."""
    return bool(_signalled)


@contextlib.contextmanager
def deferred_interrupts():
    """Within: the first SIGTERM or Ctrl-C is only recorded, and the run stops where it
    polls :func:`interrupt_pending` (after saving what it has, e.g. the state inside an FE²
    load step); a second signal stops it at once."""
    _deferring.append(True)
    try:
        yield
    finally:
        _deferring.pop()


@contextlib.contextmanager
def handled():
    """Within: SIGTERM and SIGINT raise KeyboardInterrupt (or, deferred, are recorded); the previous
    handlers and a clean state come back after."""
    previous = {sig: signal.signal(sig, _raise_interrupt) for sig in (signal.SIGTERM, signal.SIGINT)}
    _signalled.clear()
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        _signalled.clear()
