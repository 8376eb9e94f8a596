"""One owner per output: a run takes its result file for itself before touching it.

The lock is a file ``<out>.lock`` created exclusively (``O_CREAT | O_EXCL``)
that names its owner: host, process ID and the process's start time (from
``/proc``, so a reused PID is not mistaken for the owner). A second run on
the same output is refused with the owner named; a lock whose owner is no
longer alive (a killed run) is taken over.
"""

import json
import os
import socket
import time
from pathlib import Path

from rvelab.errors import SetupError


def _start_time(pid):
    """The start time of process ``pid`` in clock ticks since boot, or None if it does not exist."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return int(stat.rsplit(")", 1)[1].split()[19])  # field 22, after the command name


def _alive(owner):
    if owner.get("host") != socket.gethostname():
        return True  # another machine's run: cannot be checked, so it is respected
    pid = int(owner.get("pid", -1))
    if pid <= 0:
        return False
    started = _start_time(pid)
    if started is None:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True  # no /proc: the PID exists
    return owner.get("start") in (None, started)


class OutputLock:
    """The lock of result file ``out``; :meth:`acquire` takes it or raises :class:`SetupError`."""

    def __init__(self, out):
        self.out = Path(out)
        self.path = self.out.with_name(self.out.name + ".lock")
        self.held = False

    def owner(self):
        """The current owner's record, or None."""
        try:
            return json.loads(self.path.read_text())
        except (OSError, ValueError):
            return None

    def _recent(self):
        try:
            return time.time() - self.path.stat().st_mtime < 5.0
        except OSError:
            return False

    def acquire(self):
        me = {"host": socket.gethostname(), "pid": os.getpid(), "start": _start_time(os.getpid()),
              "since": time.strftime("%Y-%m-%d %H:%M:%S")}
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                owner = self.owner()
                if owner is None and self._recent():
                    time.sleep(0.2)  # being written by the run that just took it
                    owner = self.owner()
                if owner is not None and _alive(owner):
                    raise SetupError(
                        f"{self.out} is in use by another run (process {owner.get('pid')} on "
                        f"{owner.get('host')}, since {owner.get('since')}); wait for it to end, stop it, or "
                        f"write to another --out (the lock is {self.path})") from None
                # the owner is gone (a killed run), or the lock is being written: take it over
                try:
                    self.path.unlink()
                except FileNotFoundError:
                    pass
                continue
            except OSError as err:
                raise SetupError(f"cannot write next to the result file {self.out}: {err.strerror}") from None
            with os.fdopen(fd, "w") as fh:
                json.dump(me, fh)
            self.held = True
            return self
        raise SetupError(f"{self.out}: could not take the lock {self.path}; another run keeps taking it")

    def release(self):
        if self.held:
            try:
                if (self.owner() or {}).get("pid") == os.getpid():
                    self.path.unlink()
            except OSError:
                pass
            self.held = False

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
