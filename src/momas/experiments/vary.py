"""A sweep over task fields: `momas sweep --vary FIELD=V1,V2,...` (like Mesa's batch_run).

`Vary` is the varied fields in the order given, each with its values: (("step_policy", ("fixed",
"exact")), ("tolerance_mm", (1.0, 0.1))). Any field of the task schema (momas.schema) whose value
is a scalar or a short list can vary (`VARIABLE_FIELDS`); each value is checked by the schema's own
validators, so a value is refused exactly as `momas run` refuses it, the error naming
`vary.FIELD` (the CLI prints `--vary FIELD`). The sweep's runs are the cartesian product of its
targets, fault cases, step triples and the varied values, at most MAX_SWEEP_RUNS (momas.limits).

Two fields are the sweep's own axes and keep their columns: `scenario` (the runs' targets, what
`--scenarios` gives) and `steps` (the step triples, what `--steps-set` gives as a product); `compat`
also keeps its column. Every other varied field adds a part to the run's id and a column, named by
the field, to results.csv (its values written as `value_text` writes them).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from typing import Any

from momas.errors import InvalidInput, shown
from momas.limits import MAX_SWEEP_RUNS
from momas.schema import FIELDS, TaskRequest, canonical_name, properties, value_schema

Vary = tuple[tuple[str, tuple[Any, ...]], ...]

AXIS_OPTIONS = {"scenario": "scenarios", "steps": "steps_set"}  # the sweep's own axes, and their own options
AXIS_FIELDS = tuple(AXIS_OPTIONS)
# A mapping (trajectory_params) or a list of objects (obstacles) is not a short list; a robot other
# than the sweep's would need its own robot document shipped to the workers (RunInputs): --robot.
_NOT_VARIABLE = ("trajectory_params", "obstacles", "robot")
VARIABLE_FIELDS: tuple[str, ...] = tuple(name for name in FIELDS if name not in _NOT_VARIABLE)
COLUMN_FIELDS = ("compat",)  # varied fields that already have a column of result_columns
MAX_VARY_CHARS = 1000  # the text of one --vary FIELD=V1,V2,... (momas.cli.args.MAX_VALUE_CHARS, an option's)


def field_kind(name: str) -> tuple[str, str | None, bool]:
    """(JSON type of the value, JSON type of a list's items or None, whether None is allowed) of field `name`."""
    prop = properties()[name]
    value = value_schema(prop)
    nullable = any(s.get("type") == "null" for s in prop.get("anyOf", ()))
    return value.get("type", "string"), value.get("items", {}).get("type"), nullable


def check_vary(vary: Iterable[tuple[str, Iterable[Any]]]) -> Vary:
    """`vary` checked: known variable fields, each once, 1 or more values, each value valid alone
    for the task schema (duplicates dropped). Raises InvalidInput naming "vary.FIELD" ("vary" for
    an unknown field), with the schema's own message and allowed values."""
    out: dict[str, tuple[Any, ...]] = {}
    for name, values in vary:
        name = canonical_name(name)  # a deprecated name warns (docs/cli.md, Vocabulary)
        if name not in VARIABLE_FIELDS:
            raise unknown_field(name)
        if name in out:
            raise InvalidInput(f"vary.{name}", "given twice; give all its values in one --vary")
        values = tuple(tuple(v) if isinstance(v, list) else v for v in values)
        if not values:
            raise InvalidInput(f"vary.{name}", "needs at least one value")
        for value in values:  # checked before they are compared: a JSON value may be a mapping
            try:
                TaskRequest(**{name: value})
            except InvalidInput as exc:
                raise exc.replaced(field=f"vary.{name}") from None
        out[name] = tuple(dict.fromkeys(values))
    return tuple(out.items())


def unknown_field(name: str) -> InvalidInput:
    return InvalidInput("vary", f"unknown field {shown(name, 60)} (fields: {', '.join(VARIABLE_FIELDS)})",
                        ", ".join(VARIABLE_FIELDS))


def check_axis_options(vary: Vary, given: Iterable[str]) -> None:
    """Refuse an axis field varied (scenario, steps) with its own sweep option also `given` (scenarios, steps_set)."""
    given = set(given)
    for name, option in AXIS_OPTIONS.items():
        if name in dict(vary) and option in given:
            flag = "--" + option.replace("_", "-")
            raise InvalidInput(f"vary.{name}", f"give either {flag} or --vary {name}, not both")


def check_run_count(count: int) -> None:
    """Refuse a sweep of more than MAX_SWEEP_RUNS runs (before any run is listed)."""
    if count > MAX_SWEEP_RUNS:
        raise InvalidInput("vary", f"the sweep would have {count:,} runs, more than the limit of "
                           f"{MAX_SWEEP_RUNS:,}; vary fewer values", f"at most {MAX_SWEEP_RUNS} runs")


def extra_axes(vary: Vary) -> Vary:
    """The varied fields other than the sweep's own axes (AXIS_FIELDS)."""
    return tuple((name, values) for name, values in vary if name not in AXIS_FIELDS)


def combinations(vary: Vary) -> list[tuple[tuple[str, Any], ...]]:
    """Every combination of the extra axes' values, in product order: ((field, value), ...)."""
    axes = extra_axes(vary)
    return [tuple(zip((name for name, _ in axes), combo)) for combo in itertools.product(*(v for _, v in axes))]


def product_size(vary: Vary) -> int:
    return math.prod(len(values) for _, values in extra_axes(vary))


def vary_columns(vary: Vary) -> tuple[str, ...]:
    """The columns that the varied fields add to results.csv."""
    return tuple(name for name, _ in extra_axes(vary) if name not in COLUMN_FIELDS)


def value_text(value: Any) -> str:
    """A varied value as run ids and cells write it (and --vary reads it): none, true, 0.5, 3:4, halving."""
    if value is None or value == ():
        return "none"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (tuple, list)):
        return ":".join(value_text(v) for v in value)
    return str(value)


def vary_argv(vary: Vary) -> list[str]:
    """The `momas sweep` options of `vary` (checked): ["--vary", "FIELD=V1,V2", ...]; InvalidInput
    naming "vary.FIELD" for a text longer than the command line takes (MAX_VARY_CHARS)."""
    argv: list[str] = []
    for name, values in vary:
        text = f"{name}={','.join(value_text(v) for v in values)}"
        if len(text) > MAX_VARY_CHARS:
            raise InvalidInput(f"vary.{name}", f"at most {MAX_VARY_CHARS} characters as FIELD=V1,V2,..., got {len(text)}")
        argv += ["--vary", text]
    return argv
