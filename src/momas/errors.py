"""Errors that reach the user as a one-line message and an exit code."""


class MomasError(Exception):
    """Base class of every error momas reports to the user."""

    exit_code = 2


class InvalidInput(MomasError):
    """Bad user input: the message names the field and the allowed range (exit code 2)."""

    exit_code = 2


class RobotFileError(InvalidInput):
    """A malformed robot description; the message names the key."""


class PlatformError(MomasError):
    """The agent platform could not run or broke off (XMPP server unreachable, login refused, the
    connection lost during a task): exit code 4."""

    exit_code = 4

