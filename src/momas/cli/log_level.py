"""`--log-level LEVEL`, an option of every command: which log records reach stderr.

Without it: momas's own reports (lost agents, ignored senders) as `momas: MESSAGE` on the commands
that run agents (`runtime_reports`), and the chatter of SPADE, slixmpp and yourdfpy muted (they log
tracebacks of expected disconnections, unknown URDF tags...). With it: every logger, momas's and
the libraries', at LEVEL and up, each record named by its logger. Only the command line does this:
library code never sets another library's log level.
"""

from __future__ import annotations

import argparse
import logging
import sys

LEVELS = ("debug", "info", "warning", "error", "critical")
# The libraries muted by default, and the level each is muted to.
QUIET_LIBRARIES = {"spade": logging.CRITICAL, "SPADE": logging.CRITICAL, "slixmpp": logging.CRITICAL,
                   "yourdfpy": logging.ERROR}


def add_log_level_option(parser: argparse.ArgumentParser, default=None) -> None:
    parser.add_argument("--log-level", choices=LEVELS, default=default, type=str.lower, metavar="LEVEL",
                        help=f"log records of momas and its libraries (SPADE, slixmpp...) at LEVEL and up on "
                             f"stderr: {', '.join(LEVELS)}; default: momas's own reports only")


def configure_logging(level: str | None) -> None:
    """At the start of a command: `level` (--log-level) or None for the default (module doc)."""
    if level is None:
        for name, quiet in QUIET_LIBRARIES.items():
            logging.getLogger(name).setLevel(quiet)
        return
    logging.basicConfig(level=level.upper(), stream=sys.stderr, format="%(name)s: %(levelname)s: %(message)s",
                        force=True)
    for name in QUIET_LIBRARIES:
        logging.getLogger(name).setLevel(logging.NOTSET)


def runtime_reports(level: str | None) -> None:
    """The commands that run agents: momas's reports on stderr, INFO and up (or at `level`)."""
    momas_log = logging.getLogger("momas")
    if level is not None:  # configure_logging's handler prints them
        momas_log.setLevel(level.upper())
        return
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("momas: %(message)s"))
    momas_log.addHandler(handler)
    momas_log.setLevel(logging.INFO)
