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



def shown(value: object, width: int = 80) -> str:
    """`value` as an error message shows it: its repr, cut to `width` characters; an integer too
    long to print (Python refuses more than 4,300 digits) by its length."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 3.33 * width:
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    try:
        text = repr(value)
    except ValueError:  # a container holding such an integer
        return "a value holding an integer too long to print"
    return text if len(text) <= width else text[:width - 3] + "..."
