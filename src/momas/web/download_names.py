"""The file names of a task's downloads: what the file is, of which task, how it ended.

"momas-scenario2-thesis-stalled-trace-3f2a9c1b7d4e.tsv", "momas-target-330_-630_1080-normal-reached-
error-figure-3f2a9c1b7d4e.png": the task (scenario or target in mm; the robot unless the default
one), the mode, the status, the content, then the id (two downloads of different tasks never
share a name). Only letters, digits, '.', '_' and '-': safe in a Content-Disposition header.
"""

from __future__ import annotations

import re

from momas.robot.catalog import DEFAULT_ROBOT

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")
FILES = ("trace", "result", "timed-trajectory", "rosbag")  # the downloads that are not figures


def download_name(task, content: str, extension: str) -> str:
    """The name of `task`'s download `content` (one of FILES, or a figure's name) with `extension`."""
    request = task.request_json()
    if request.get("scenario") is not None:
        what = f"scenario{request['scenario']}"
    else:
        what = "target" + "_".join(f"{v:g}" for v in request.get("target_mm") or ())
    parts = ["momas", what]
    if request.get("robot", DEFAULT_ROBOT) != DEFAULT_ROBOT:
        parts.insert(1, request["robot"])
    parts += ["thesis" if request.get("compat") else "normal", task.status()["status"] or task.state,
              content if content in FILES else f"{content}-figure", task.id]
    return _UNSAFE.sub("_", "-".join(parts)) + f".{extension}"
