"""The scenario files shipped with momas (scenarios/examples/*.yaml), as web API task bodies.

The form offers them by name; the browser fills its fields from the body and starts the task
with POST /api/tasks like any other. No request names a path: only these files are read.
"""

from __future__ import annotations

import dataclasses
from importlib import resources
from typing import Any

from momas.limits import MAX_WEB_ROUNDS
from momas.scenario_files import load_scenario_file
from momas.schema import TaskRequest
from momas.web.schemas import TaskBody, body_json

EXAMPLES = resources.files("momas.scenarios").joinpath("examples")


def example_files() -> list[dict[str, Any]]:
    """[{name, description, body}] for every shipped example, by name; description: the file's comment."""
    out = []
    for entry in sorted(EXAMPLES.iterdir(), key=lambda e: e.name):
        if not entry.name.endswith(".yaml"):
            continue
        comment = [line.lstrip("# ").strip() for line in entry.read_text().splitlines() if line.startswith("#")]
        out.append({"name": entry.name.removesuffix(".yaml"), "description": " ".join(comment),
                    "body": request_body(load_scenario_file(entry))})
    return out


def request_body(request: TaskRequest) -> dict[str, Any]:
    """The TaskBody JSON (defaults left out) of a task; its round limit at most a web task's
    (MAX_WEB_ROUNDS: a file that leaves it out has the command line's larger default)."""
    fields = dataclasses.asdict(request)
    fields["max_rounds"] = min(fields["max_rounds"], MAX_WEB_ROUNDS)
    return body_json(TaskBody(**fields), exclude_defaults=True)
