"""The registry of the outputs a run writes to a path given by the user: `momas run` builds its
options from it (`--trace`, `--sniff`, `--trace-csv`: one option per format, its check before the
robot is loaded, its sink, what an interrupted run says it wrote).

Adding a format: its sink's module (a momas.outputs.OutputSink whose constructor takes the path),
its line in PATH_OUTPUTS, its test and its doc page (docs/extending.md: a worked example). The
motion outputs (the timed trajectory and the ROS 2 bag: options of their own, the bag on the
trajectory's time line) and the result JSON (`--json`) are not path outputs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from momas.outputs import OutputSink, SniffSink, TraceSink
from momas.trace_csv import TraceCsvSink


@dataclass(frozen=True, slots=True)
class PathOutput:
    """One format: `field` (the option --field-with-dashes, and the field its errors name), the
    option's `metavar` and `help`, `noun` (what an interrupted run says it wrote) and `sink`
    (the path -> its OutputSink)."""

    field: str
    metavar: str
    help: str
    noun: str
    sink: Callable[[str | Path], OutputSink]

    @property
    def option(self) -> str:
        return "--" + self.field.replace("_", "-")


PATH_OUTPUTS: tuple[PathOutput, ...] = (
    PathOutput("trace", "PATH", "write the trace (TSV) here", "the trace", TraceSink),
    PathOutput("sniff", "PATH", "record every ACL message here (JSON lines; see momas sniff)", "the sniff", SniffSink),
    PathOutput("trace_csv", "PATH.csv", "write the trace as CSV here (the TSV's columns; docs/trace.md)",
               "the CSV trace", TraceCsvSink),
)
