"""Errors that reach the user as a one-line message and an exit code."""

from string import ascii_lowercase

_NAME_CHARS = frozenset(ascii_lowercase + "_")


class MomasError(Exception):
    """Base class of every error momas reports to the user: `MomasError(field, message)`, its text
    "field: message" (the field: the input or option it is about, None if none; see InvalidInput)."""

    exit_code = 2
    within: tuple[str, ...] = ()  # the places around the field, outermost first (InvalidInput.in_file)

    def __init__(self, field: str | None, message: str):
        super().__init__(field, message)
        self.field, self.message = field, message

    def __str__(self) -> str:
        return ": ".join(self.parts())

    def parts(self) -> tuple[str, ...]:
        """The parts of the one-line text, outermost first: the places around the field (`within`),
        the field, the message."""
        return tuple(part for part in (*self.within, self.field, self.message) if part is not None)

    @property
    def outermost(self) -> str | None:
        """The first place the message names: the field that named a file, a file, or the field."""
        return self.within[0] if self.within else self.field


class InvalidInput(MomasError):
    """Bad user input (exit code 2): `InvalidInput(field, message, allowed=None, *, file=None)`.

    - `field`: where the bad value is, as the user spells it: a task field or option name
      ("target_mm", "--host"), or a path into a nested value, one string, keys joined by "." and list
      positions in brackets ("obstacles[0].circle", "base.footprint_mm"); inside a file, the key's
      path there ("<top>": the whole file). None only for an error that no input name fits.
    - `message`: what is wrong, with the allowed range ("must be an integer in 1..5, got 9").
    - `allowed`: the allowed range or choices alone, as text ("an integer in 1..5"), when the site
      states one (must_be, unknown_key, the schema's checks); for programs: the message says it too.
    - `file`: the file (or document) the field is a key of (a robot file's path), when it is one.

    `str(exc)` is the one line users see: "field: message", after the places around the field
    (`exc.within`, outermost first: "scenario_file: PATH: faults.round: why"). `under(parent)`
    re-roots the field, `in_file(path, given_by)` places the error in a file: read these
    attributes, never the text back (tests/test_errors_carry_field.py holds that rule).
    """

    exit_code = 2

    def __init__(self, field: str | None, message: str, allowed: str | None = None, *, file: str | None = None):
        super().__init__(field, message)
        self.allowed = allowed
        if file is not None:
            self.within = (str(file),)

    def replaced(self, **changes) -> "InvalidInput":
        """A copy of this error (same class) with `changes` to field, message, allowed or within."""
        values = {"field": self.field, "message": self.message, "allowed": self.allowed, "within": self.within}
        values.update(changes)
        error = type(self)(values["field"], values["message"], values["allowed"])
        error.within = tuple(values["within"])
        return error

    def under(self, parent: str) -> "InvalidInput":
        """This error with its field re-rooted under `parent`: "obstacles[0]" + "circle" gives
        "obstacles[0].circle", + "[2]" gives "obstacles[0][2]", + no field gives "obstacles[0]"."""
        if self.field is None:
            return self.replaced(field=parent)
        return self.replaced(field=parent + self.field if self.field.startswith("[") else f"{parent}.{self.field}")

    def in_file(self, path: str, given_by: str | None = None) -> "InvalidInput":
        """This error as one inside the file `path`, which the field `given_by` named (scenario_file):
        its text "given_by: path: ..." ."""
        return self.replaced(within=(*(() if given_by is None else (given_by,)), str(path), *self.within))


def must_be(field: str, allowed: str, got: str) -> InvalidInput:
    """The error of a value outside its range or choices: "field: must be ALLOWED, got GOT", with
    `allowed` ("an integer in 1..5", "one of direct, spade") as exc.allowed; `got` the value as the
    message shows it."""
    return InvalidInput(field, f"must be {allowed}, got {got}", allowed)


def unknown_key(field: str, keys) -> InvalidInput:
    """The error of a key not among `keys`: "field: unknown key (allowed: A, B)", allowed "A, B"."""
    allowed = ", ".join(keys)
    return InvalidInput(field, f"unknown key (allowed: {allowed})", allowed)


def is_name(text: str | None) -> bool:
    """Whether `text` is a plain field name (lower-case letters and "_": "fault_round", not
    "obstacles[0]", "--host" or a path)."""
    return bool(text) and set(text) <= _NAME_CHARS


def split_field(field: str) -> tuple[str, str]:
    """A field path's root name and the rest: "obstacles[0].circle" -> ("obstacles", "[0].circle")."""
    cut = min((i for i in (field.find("."), field.find("[")) if i >= 0), default=len(field))
    return field[:cut], field[cut:]


def field_parts(field: str | None) -> tuple[str, ...] | None:
    """The names and list positions of a field path, ("obstacles", "0", "circle") for
    "obstacles[0].circle"; None unless `field` is such a path of plain names (is_name) and positions."""
    if not field:
        return None
    root, rest = split_field(field)
    parts = [root]
    while rest:
        if rest.startswith("["):
            part, bracket, rest = rest[1:].partition("]")
            ok = bool(bracket) and part.isascii() and part.isdigit()
        elif rest.startswith("."):
            part, rest = split_field(rest[1:])
            ok = is_name(part)
        else:
            return None
        if not ok:
            return None
        parts.append(part)
    return tuple(parts) if is_name(root) else None


class RobotFileError(InvalidInput):
    """A malformed robot description: the field is the key in the file (`file`)."""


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
