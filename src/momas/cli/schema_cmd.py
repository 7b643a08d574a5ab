"""`momas schema`: the task schema, as a table or as JSON Schema (draft 2020-12)."""

from __future__ import annotations

import argparse
import json

from momas.cli.task_options import shown
from momas.scenario_files import file_key
from momas.schema import allowed_text, task_json_schema

COLUMNS = ("field (web API)", "CLI option", "scenario file", "unit", "default", "allowed")


def register(commands) -> None:
    schema = commands.add_parser("schema", help="print the task schema: every field with its CLI option, unit, "
                                                "default and range (the web API's body, GET /api/schema/task)")
    schema.add_argument("--json", action="store_true", help="print the JSON Schema (draft 2020-12) instead of a table")
    schema.set_defaults(handler=cmd_schema)


def cmd_schema(args: argparse.Namespace) -> int:
    schema = task_json_schema()
    print(json.dumps(schema, indent=2) if args.json else schema_table(schema))
    return 0


def schema_table(schema: dict) -> str:
    """One line per field: its name (the web API's), CLI option, scenario-file key, unit, default and
    allowed values; then the deprecated names and options, still accepted with a warning
    (docs/cli.md, Vocabulary)."""
    rows, renamed, options = [COLUMNS], [], []
    for name, prop in schema["properties"].items():
        default = prop.get("default")
        rows.append((name, prop.get("x-cli-option", "-"), file_key(name), prop.get("x-unit", "-"),
                     "-" if default in (None, []) else shown(default), allowed_text(prop)))
        renamed += [f"{old} -> {name}" for old in prop.get("x-deprecated-names", ())]
        options += [f"{old} -> {prop['x-cli-option']}" for old in prop.get("x-deprecated-cli-options", ())]
    widths = [max(len(row[k]) for row in rows) for k in range(len(COLUMNS) - 1)]
    lines = ["  ".join(cell.ljust(width) for cell, width in zip(row, widths)) + "  " + row[-1] for row in rows]
    return "\n".join([*lines, "", "deprecated names, still accepted with a warning: " + ", ".join(renamed),
                      "deprecated options, still accepted with a warning: " + ", ".join(options)])
