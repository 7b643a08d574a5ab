"""`momas sweep --vary FIELD=V1,V2,...`: the text of one --vary read into (field, values).

Values are comma-separated; a list value (steps, broken_joints, min_steps...) writes its items
separated by ":" (`--vary steps=1:5:1,2:10:1`, `--vary broken_joints=none,3,3:4`); "none" is a field's
"not given" (compat normal mode, no fault_round) or, for a list, the empty list. Each value is
read as `momas run` reads the field's option (cli.args) and then checked by the task schema
(momas.experiments.vary.check_vary); errors name "vary.FIELD", which `momas sweep` prints as
`--vary FIELD`.
"""

from __future__ import annotations

import argparse
from typing import Any

from momas.cli.args import finite, integer
from momas.errors import InvalidInput, shown
from momas.schema import canonical_name
from momas.experiments.vary import MAX_VARY_CHARS, VARIABLE_FIELDS, field_kind, unknown_field

_SCALARS = {"integer": integer, "number": finite}


def vary_text(text: str) -> tuple[str, tuple[Any, ...]]:
    """(field, values) of "FIELD=V1,V2,..."; InvalidInput naming "vary" or "vary.FIELD" if it cannot be read."""
    if len(text) > MAX_VARY_CHARS:
        raise InvalidInput("vary", f"at most {MAX_VARY_CHARS} characters, got {len(text)}")
    name, equals, values = text.partition("=")
    name = canonical_name(name.strip())
    if not equals or not values:
        raise InvalidInput("vary", f"expected FIELD=V1,V2,... got {shown(text, 60)}", "FIELD=V1,V2,...")
    if name not in VARIABLE_FIELDS:
        raise unknown_field(name)
    kind, items, nullable = field_kind(name)
    try:
        return name, tuple(_value(v.strip(), kind, items, nullable) for v in values.split(","))
    except argparse.ArgumentTypeError as exc:
        raise InvalidInput(f"vary.{name}", str(exc)) from None


def _value(text: str, kind: str, items: str | None, nullable: bool) -> Any:
    if text == "none" and (nullable or kind == "array"):
        return None if nullable else ()
    if kind == "array":
        return tuple(_SCALARS.get(items or "", str)(item) for item in text.split(":"))
    if kind == "boolean":
        if text not in ("true", "false"):
            raise argparse.ArgumentTypeError(f"expected true or false, got {shown(text, 60)}")
        return text == "true"
    return _SCALARS.get(kind, str)(text)
