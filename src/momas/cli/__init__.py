"""The `momas` command line (momas.cli.main). While the command line's modules are imported (a
second or more on a loaded machine), Ctrl-C ends `momas` with one line and exit 130, not a
traceback of the import in progress: `main` then puts Python's own SIGINT handler back."""

import os
import signal
import sys
import threading


def _interrupted_while_starting(_signum, _frame) -> None:  # a signal handler
    os.write(2, b"momas: interrupted (SIGINT) while starting\n")
    os._exit(128 + signal.SIGINT)


def end_of_start_up() -> None:
    """Python's SIGINT handler again (KeyboardInterrupt), once the command line is imported."""
    if signal.getsignal(signal.SIGINT) is _interrupted_while_starting:
        signal.signal(signal.SIGINT, signal.default_int_handler)


if os.path.basename(sys.argv[0] if sys.argv else "") in ("momas", "__main__.py") \
        and threading.current_thread() is threading.main_thread() \
        and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
    signal.signal(signal.SIGINT, _interrupted_while_starting)
