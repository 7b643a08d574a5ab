"""SIGINT and SIGTERM in the command line (docs/interrupts.md).

Every command: SIGINT (Ctrl-C) raises KeyboardInterrupt as Python does, SIGTERM (SIGHUP, SIGQUIT
and SIGUSR1 alike) raises `Interrupted`, a KeyboardInterrupt too, so that the code which cleans up after a Ctrl-C (temporary
files, a sweep's progress file) does so after a SIGTERM; `momas` then prints one line and exits
128 + the signal's number (130, 143), as a shell reports a process a signal ended.

`momas run` does better inside `StopOnSignals`: the first signal asks the supervisor to stop when
the next round would open (status "interrupted"), so that the run ends between rounds and writes
what it did; a second signal raises `Interrupted` at once.
"""

from __future__ import annotations

import os
import signal
import sys
import threading

# Ended like SIGTERM (their default would kill the process without its clean-up: *.tmp files left).
TERMINATING = (signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1)
SIGNALS = (signal.SIGINT, *TERMINATING)
AGAIN_S = 0.001  # a swallowed KeyboardInterrupt is raised again this long after (s)


def exit_code(signum: int) -> int:
    """The exit code of a command ended by signal `signum`: 128 + its number (SIGINT 130, SIGTERM 143)."""
    return 128 + signum


class Interrupted(KeyboardInterrupt):
    """A signal ended the command; `signum` says which."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def raise_interrupted(signum: int, frame) -> None:  # a signal handler
    raise Interrupted(signum)


def _main_thread() -> bool:
    """Signal handlers can only be set there (momas.cli.main.main called from another thread: none)."""
    return threading.current_thread() is threading.main_thread()


def terminate_like_ctrl_c() -> None:
    """SIGTERM (and SIGHUP, SIGQUIT, SIGUSR1) raise Interrupted (a KeyboardInterrupt) from now on,
    in the main thread; a KeyboardInterrupt that a finalizer swallows is raised again."""
    if _main_thread():
        for signum in TERMINATING:
            signal.signal(signum, raise_interrupted)
        if not isinstance(sys.unraisablehook, _SignalAgain):
            sys.unraisablehook = _SignalAgain(sys.unraisablehook)


class _SignalAgain:
    """sys.unraisablehook: a KeyboardInterrupt (Ctrl-C, Interrupted) raised in a finalizer or a
    weakref callback (matplotlib's WeakKeyDictionary, the garbage collector) is one Python can only
    print and ignore ("Exception ignored in: ..."), and the command went on to exit 0. It is
    raised again instead, silently, AGAIN_S later (SIGALRM: not from here, where it would be
    ignored again), and again if it lands in a finalizer again; `swallowed` is it until then."""

    def __init__(self, hook):
        self.hook = hook
        self.swallowed: KeyboardInterrupt | None = None
        self._inside = False

    def __call__(self, unraisable) -> None:
        if not isinstance(unraisable.exc_value, KeyboardInterrupt):
            self.hook(unraisable)
            return
        self._inside = True
        self.swallowed = unraisable.exc_value
        signal.signal(signal.SIGALRM, self._raise_again)
        signal.setitimer(signal.ITIMER_REAL, AGAIN_S)
        self._inside = False

    def _raise_again(self, signum: int, frame) -> None:
        if self.swallowed is None:  # raised by raise_swallowed already
            return
        if self._inside:  # not inside the hook itself: ignored there
            signal.setitimer(signal.ITIMER_REAL, AGAIN_S)
            return
        exc, self.swallowed = self.swallowed, None
        raise exc


def raise_swallowed() -> None:
    """Raise the KeyboardInterrupt that a finalizer swallowed and that is not raised again yet (the
    command ended first): the command ends as interrupted all the same."""
    hook = sys.unraisablehook
    if isinstance(hook, _SignalAgain) and hook.swallowed is not None:
        signal.setitimer(signal.ITIMER_REAL, 0)
        exc, hook.swallowed = hook.swallowed, None
        raise exc


class StopOnSignals:
    """Within `with`: SIGINT or SIGTERM asks the supervisor given to `attach` (now or later) to stop
    when the next round would open (status "interrupted"); a second signal raises Interrupted.
    `signum`: the first signal received, None if none."""

    def __init__(self):
        self.signum: int | None = None
        self._supervisor = None
        self._previous: dict[int, object] = {}

    def __enter__(self) -> StopOnSignals:
        for signum in SIGNALS if _main_thread() else ():
            if signal.getsignal(signum) is not signal.SIG_IGN:  # ignored (nohup, `&` in a script): still
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc_info) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)

    def attach(self, supervisor) -> None:
        """The supervisor of the running task (momas.api.run_task's on_supervisor)."""
        self._supervisor = supervisor
        if self.signum is not None:
            supervisor.request_stop("interrupted")

    def _handle(self, signum: int, frame) -> None:
        if self.signum is not None:
            raise Interrupted(signum)
        self.signum = signum
        if self._supervisor is not None:
            self._supervisor.request_stop("interrupted")
