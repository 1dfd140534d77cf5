"""Ctrl-C during an episode, taken at a tick's end: the episode stops there and its log is
finished, however deep in compiled code or a library callback the signal arrived.

A KeyboardInterrupt raised inside a callback that C code calls (FCL's, for one) can be
swallowed by it, and the episode would run on; so while an episode runs, SIGINT only sets a
flag the loop reads each tick. A second Ctrl-C raises at once, for a user who will not wait.
"""

from __future__ import annotations

import signal
import threading
from types import FrameType, TracebackType
from typing import Any


class StopOnInterrupt:
    """``with StopOnInterrupt() as stop: ... if stop.requested: ...`` (main thread only;
    elsewhere, or with a handler of the caller's own in place, it does nothing)."""

    def __init__(self) -> None:
        """Nothing asked yet."""
        self.requested = False
        self._previous: Any = None
        self._installed = False

    def __enter__(self) -> StopOnInterrupt:
        """Take over SIGINT if this is the main thread and nobody else has."""
        if (
            threading.current_thread() is threading.main_thread()
            and signal.getsignal(signal.SIGINT) is signal.default_int_handler
        ):
            self._previous = signal.signal(signal.SIGINT, self._handle)
            self._installed = True
        return self

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        """The first Ctrl-C asks for a stop; the second one raises."""
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Put the previous handler back."""
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)
            self._installed = False
