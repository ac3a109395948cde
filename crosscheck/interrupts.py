"""SIGINT and SIGTERM as an exception the run unwinds with: exit 130 or 143, one line, no traceback.

Installed first thing in the process (`python -m crosscheck` and the `crosscheck` script), so that a signal
arriving while modules still import is handled as one arriving mid-run. The handler raises `Interrupted` once
(later signals are ignored while the run unwinds) and records it: a signal whose exception Python swallowed (one
raised inside a weakref callback or a `__del__`, "Exception ignored in ...") is raised again at the next
checkpoint (`check()`), so an interrupted run never goes on to replace the report.
"""

from __future__ import annotations

import contextlib
import signal
import sys
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any

SIGNALS = (signal.SIGINT, signal.SIGTERM)
_received: list[int] = []


class Interrupted(BaseException):
    """SIGINT or SIGTERM during a run: the run stops, the previous report stays as it was. A BaseException, as
    KeyboardInterrupt is, so that no handler of a scene's errors takes it for that scene's failure."""

    def __init__(self, signal_number: int) -> None:
        super().__init__(signal.Signals(signal_number).name)
        self.exit_code = 128 + signal_number


def _handler(number: int, frame: FrameType | None) -> None:
    first = not _received
    _received.append(number)
    if first:
        raise Interrupted(number)


def install() -> None:
    """Handle SIGINT and SIGTERM from now on (the main thread only, as Python's signals are); an Interrupted that
    Python swallows is not printed as "Exception ignored" (check() raises it again)."""
    for number in SIGNALS:
        signal.signal(number, _handler)
    if not getattr(sys.unraisablehook, "keeps_interrupts", False):
        sys.unraisablehook = _quiet_about_interrupts(sys.unraisablehook)


def _quiet_about_interrupts(previous: Callable[[Any], object]) -> Callable[[Any], object]:
    def hook(unraisable: Any) -> object:
        if isinstance(unraisable.exc_value, Interrupted):
            return None
        return previous(unraisable)

    hook.keeps_interrupts = True  # type: ignore[attr-defined]
    return hook


def pending() -> Interrupted | None:
    """The interrupt a signal asked for, if one came (raised or swallowed)."""
    return Interrupted(_received[0]) if _received else None


def check() -> None:
    """Raise Interrupted if a signal came, even one whose exception was swallowed on the way."""
    if _received:
        raise Interrupted(_received[0])


@contextlib.contextmanager
def handled() -> Iterator[None]:
    """The handlers for the duration of the block, the previous ones back after it (for callers in a process of
    their own, tests among them)."""
    previous = {number: signal.getsignal(number) for number in SIGNALS}
    _received.clear()
    install()
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        _received.clear()


def entry() -> None:
    """The `crosscheck` console script: handlers before the CLI's imports, then the CLI."""
    install()
    try:
        from crosscheck.cli import main

        code = main()
    except Interrupted as error:  # before main() could handle it: while importing
        sys.stderr.write(f"interrupted ({error})\n")
        code = error.exit_code
    sys.exit(code)
