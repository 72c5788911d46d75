"""Progress bars with an ETA on stderr for long jobs (simulation, video, sweeps); ``-q`` silences them.

The loops do not talk to tqdm: at each tick boundary they call
:func:`runsim.record.interrupt.poll` with the number of ticks done, which stores one integer
(nothing on the 1 kHz path allocates, throws or prints). :func:`track` draws the bar from a
background thread that reads that counter four times a second, and only once the stage has
run for ``DELAY_S`` (short jobs show nothing).
"""

from __future__ import annotations

import contextlib
import sys
import threading
from typing import Iterator

from runsim.record import interrupt

__all__ = ["DELAY_S", "set_enabled", "enabled", "track"]

#: A stage shorter than this shows no bar (the issue: "every job longer than ~2 s").
DELAY_S = 1.0
_REFRESH_S = 0.25

_enabled = True


def set_enabled(flag: bool) -> None:
    """Show (True, the default) or hide (False: ``runsim -q``) every progress bar of this process."""
    global _enabled
    _enabled = bool(flag)


def enabled() -> bool:
    return _enabled


@contextlib.contextmanager
def track(total: int, desc: str, *, unit: str = "ticks", scale: float = 1.0) -> Iterator[None]:
    """Show a bar for a stage of ``total`` units while the block runs (see the module docstring).

    ``scale`` converts counted units for display (a tick of 1 ms shown in simulated seconds:
    ``unit="s", scale=dt``). Resets the progress counter on entry.
    """
    interrupt.poll(0)
    if not _enabled or total <= 0:
        yield
        return
    from tqdm import tqdm

    shown_total = total * scale
    # "desc:  42%|####      | 8.4/20.0 s [00:03<00:04]"
    count = "{n:.1f}/{total:.1f}" if scale != 1.0 else "{n_fmt}/{total_fmt}"
    bar = tqdm(total=shown_total, desc=desc, file=sys.stderr, delay=DELAY_S, leave=False, dynamic_ncols=True,
               mininterval=_REFRESH_S, bar_format="{desc}: {percentage:3.0f}%|{bar}| " + count + f" {unit}"
               " [{elapsed}<{remaining}]")
    stop = threading.Event()

    def draw() -> None:
        last: float = 0
        while not stop.wait(_REFRESH_S):
            done = min(interrupt.progress(), total)
            now = done * scale if scale != 1.0 else done
            if now > last:
                bar.update(now - last)
                last = now

    thread = threading.Thread(target=draw, name="runsim-progress", daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()
        bar.close()
