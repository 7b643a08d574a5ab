"""The scenario files shipped with momas (scenarios/examples/*.yaml), as web API task bodies.

The form offers them by name; the browser fills its fields from the body and starts the task
with POST /api/tasks like any other. No request names a path: only these files are read.
"""

from __future__ import annotations

import dataclasses
from importlib import resources
from typing import Any

from momas.scenarios.files import load_scenario_file
from momas.web.schemas import TaskBody

EXAMPLES = resources.files("momas.scenarios").joinpath("examples")
# TaskRequest field -> TaskBody field, where the web API uses the command line's shorter name.
BODY_NAMES = {"target_mm": "target", "joints_deg": "joints", "tolerance_mm": "tolerance",
              "target_orientation_deg": "target_orientation", "orientation_weight_mm_per_deg": "orientation_weight"}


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


def request_body(request) -> dict[str, Any]:
    """The TaskBody JSON (defaults left out) of a momas.api.TaskRequest."""
    fields = {}
    for field in dataclasses.fields(request):
        value = getattr(request, field.name)
        if isinstance(value, tuple):
            value = [list(v) if isinstance(v, tuple) else v for v in value]
        fields[BODY_NAMES.get(field.name, field.name)] = value
    return TaskBody(**fields).model_dump(mode="json", exclude_defaults=True)
