"""The command-line options of a task, derived from the task schema (momas.schema).

Each schema field with an `x-cli-option` becomes that option: its help is the field's description
(with its default), its argparse type follows the field's JSON Schema type (vectors of numbers are
comma-separated, booleans are flags, choices come from the enum). An option not given is None, so
that a scenario file's value or the schema's default applies.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from typing import Any

from momas.api import resolve
from momas.cli.args import finite, floats, integer, ints
from momas.cli.renamed import add_renamed_option
from momas.control.trajectory import parse_params_text
from momas.errors import InvalidInput
from momas.scenario_files import load_scenario_file, scenario_file_error
from momas.schema import FIELDS, TaskRequest, properties, value_schema

# Given separately by the commands (momas run: one of --scenario, --target, --scenario-file).
WHERE_FIELDS = ("scenario", "target_mm")


def add_field_option(parser, name: str, default: Any = None) -> None:
    """Add the option of schema field `name` to `parser` (or an argument group); `default` None: not given."""
    prop = properties()[name]
    value = value_schema(prop)
    help_text = prop["description"]
    if prop.get("default") not in (None, [], False):
        help_text += f"; default {shown(prop['default'])}"
    option, old = prop["x-cli-option"], prop.get("x-deprecated-cli-options", ())
    if value.get("type") == "boolean":
        add_renamed_option(parser, option, old, dest=name, action="store_true", default=default, help=help_text)
        return
    choices = value.get("enum") or ([value["const"]] if "const" in value else None)
    kwargs: dict[str, Any] = {"dest": name, "default": default, "help": help_text}
    if choices:
        kwargs["choices"] = choices
    else:
        kwargs["metavar"] = prop.get("x-cli-metavar")
        kwargs["type"] = _parser_of(value)
        if value.get("type") == "object":
            kwargs.update(nargs="+", type=str)
    add_renamed_option(parser, option, old, **kwargs)


def shown(value: Any) -> str:
    """A value as the command line writes it: 1,5,1 for a vector, 1 for 1.0, false for False."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, list):
        return ",".join(map(shown, value))
    return f"{value:g}" if isinstance(value, float) else str(value)


def _parser_of(value: dict[str, Any]):
    """The argparse type of a JSON Schema value: comma-separated numbers or integers, a number, a string."""
    kind = value.get("type")
    if kind == "array":
        if value.get("items", {}).get("type") == "integer":
            return ints
        count = value.get("minItems") if value.get("minItems") == value.get("maxItems") else None
        return floats(count)
    return {"integer": integer, "number": finite}.get(kind, str)


def add_task_options(parser: argparse.ArgumentParser) -> None:
    """The options that describe a task, besides where it is (WHERE_FIELDS)."""
    for name in FIELDS:
        if name not in WHERE_FIELDS and "x-cli-option" in properties()[name]:
            add_field_option(parser, name)


def value_options() -> set[str]:
    """The options whose value may start with a minus sign ("--target -330,-630,1080"): number vectors."""
    return {prop["x-cli-option"] for prop in properties().values()
            if "x-cli-option" in prop and value_schema(prop).get("items", {}).get("type") == "number"}


def request_from_args(args: argparse.Namespace) -> TaskRequest:
    """The task of the options; with --scenario-file, the file's task with the options given on top."""
    given = {name: getattr(args, name, None) for name in FIELDS}
    if given["trajectory_params"] is not None:
        given["trajectory_params"] = parse_params_text(given["trajectory_params"])
    given = {name: value for name, value in given.items() if value is not None}
    path = getattr(args, "scenario_file", None)
    if path is None:
        return TaskRequest(**given)
    return replace(checked_file_request(path), **given)


def checked_file_request(path: str) -> TaskRequest:
    """The task of a scenario file, checked whole (momas.api.resolve); errors name the file and the key."""
    request = load_scenario_file(path)
    try:
        resolve(request)
    except InvalidInput as exc:
        raise scenario_file_error(path, exc) from None
    return request
