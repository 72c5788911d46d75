"""Ctrl-C (SIGINT) and SIGTERM stop a job at the next tick boundary, and nothing is lost.

The CLI runs every job inside :func:`catch_signals`: while it is active the first SIGINT or
SIGTERM only sets a flag and remembers the signal. Every loop of a job polls
:func:`stop_requested` at its tick boundaries (the point-mass loop, the stand/push/swing and
running loops in MuJoCo, the sweeps of the experiments, the video encoder) and stops there
with the reason ``"interrupted"``; the job then writes its log so far and its partial results
(``"outcome": "interrupted"``), and the CLI prints one line and exits with 128 + the signal's
number (130 for SIGINT, 143 for SIGTERM), as a shell does.

A second signal while a stop is pending raises :class:`Interrupted` at once (the user insists:
the wrap-up, e.g. a slow plot, is abandoned). Outside :func:`catch_signals` nothing changes:
library users keep Python's own KeyboardInterrupt.

``poll(done)`` is the same check that also records how much of the stage is done, for the
progress bar (:mod:`runsim.record.progress`). Polling is one call that reads a module global: cheap enough for the 1 kHz loops, and it never
allocates, throws or prints.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator

__all__ = ["Interrupted", "catch_signals", "unpolled", "poll", "stop_requested", "stop_signal", "exit_status", "request_stop",
           "progress", "signal_name", "INTERRUPTED"]

#: The ``outcome`` and ``reason`` of a job stopped by a signal.
INTERRUPTED = "interrupted"

_signum: int | None = None
_done = 0
_unpolled = 0


class Interrupted(Exception):
    """A job was stopped by a signal where it could not stop at a tick boundary."""

    def __init__(self, signum: int) -> None:
        super().__init__(f"stopped by {signal_name(signum)}")
        self.signum = signum


def signal_name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


def stop_requested() -> bool:
    """True once SIGINT or SIGTERM arrived inside :func:`catch_signals` (poll at tick boundaries)."""
    return _signum is not None


def poll(done: int) -> bool:
    """At a tick boundary: record ``done`` units of work (for :mod:`runsim.record.progress`) and
    return :func:`stop_requested`. ``if poll(k + 1): break`` at the end of tick k."""
    global _done
    _done = done
    return _signum is not None


def progress() -> int:
    """The ``done`` of the last :func:`poll` (read by the progress bar's thread)."""
    return _done


def stop_signal() -> int | None:
    """The signal that requested the stop (signal.SIGINT / SIGTERM), or None."""
    return _signum


def exit_status(signum: int | None = None) -> int:
    """The exit status of a job stopped by ``signum`` (default: the pending one): 128 + its number."""
    s = _signum if signum is None else signum
    if s is None:
        raise ValueError("no stop was requested")
    return 128 + int(s)


def request_stop(signum: int = signal.SIGINT) -> None:
    """Request a stop as if ``signum`` had arrived (for code that stops a job from inside)."""
    global _signum
    _signum = int(signum)


def _handler(signum: int, frame: object) -> None:
    global _signum
    if _signum is not None or _unpolled:
        # a second signal, or code that does not poll: stop now, wherever the job is
        _signum = int(signum) if _signum is None else _signum
        raise Interrupted(signum)
    _signum = int(signum)


@contextlib.contextmanager
def unpolled() -> Iterator[None]:
    """A block that does not poll (e.g. one waiting on a process pool): a signal inside it raises
    :class:`Interrupted` at once instead of waiting for a tick boundary that never comes."""
    global _unpolled
    _unpolled += 1
    try:
        yield
    finally:
        _unpolled -= 1


@contextlib.contextmanager
def catch_signals(signals: tuple[int, ...] = (signal.SIGINT, signal.SIGTERM)) -> Iterator[None]:
    """Turn ``signals`` into the :func:`stop_requested` flag for the duration of the block.

    Only the main thread can install signal handlers; elsewhere the block changes nothing.
    The flag is cleared on entry and the previous handlers are restored on exit.
    """
    global _signum
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _signum = None
    old = {s: signal.signal(s, _handler) for s in signals}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
