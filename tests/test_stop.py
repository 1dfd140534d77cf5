"""Ctrl-C during an episode: the first asks the loop to stop, the second raises."""

from __future__ import annotations

import os
import signal

import pytest

from runner.stop import StopOnInterrupt


def test_the_first_ctrl_c_asks_the_second_raises_and_the_handler_comes_back() -> None:
    before = signal.getsignal(signal.SIGINT)
    with StopOnInterrupt() as stop:
        assert not stop.requested
        os.kill(os.getpid(), signal.SIGINT)
        assert stop.requested  # asked, and nothing raised where the signal landed
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
    assert signal.getsignal(signal.SIGINT) is before


def test_a_handler_of_the_caller_s_own_is_left_alone() -> None:
    seen = []
    previous = signal.signal(signal.SIGINT, lambda *_: seen.append(1))
    try:
        with StopOnInterrupt() as stop:
            os.kill(os.getpid(), signal.SIGINT)
            assert seen == [1] and not stop.requested
    finally:
        signal.signal(signal.SIGINT, previous)
