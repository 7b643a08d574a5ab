"""The resource limits of momas, in one place (docs/limits.md: what a user sees over each, how to change it).

Every input a user or a client controls is bounded before it is worked on, so that one request
or one file cannot exhaust the machine:

- MAX_OBSTACLES: obstacles per task (a task field's bound: momas.schema states it, `momas schema`
  prints it). Each round costs time proportional to the obstacles.
- MAX_JOINTS: joints per robot (robot files, URDF, synthetic:N). The round, the agents and the
  reachability check grow with the joints.
- File sizes read (scenario files, robot YAML and URDF files): at most `max_file_bytes()` bytes,
  DEFAULT_MAX_FILE_BYTES unless the environment variable MOMAS_MAX_FILE_BYTES says otherwise; a
  longer file (or a device such as /dev/zero) is refused after reading one byte more than the limit.
- MAX_TRAJECTORY_SAMPLES: samples of a timed trajectory (`momas run --timed-trajectory`: its
  duration times --sample-hz); a longer one is refused before anything is written.
- The web API's request bodies: DEFAULT_MAX_BODY_BYTES (`momas serve --max-body-bytes`), JSON
  nested at most MAX_JSON_DEPTH deep; a web task's rounds (max_rounds) at most MAX_WEB_ROUNDS.

- The numbers of a task and of a robot file (docs/limits.md, "Ranges"): lengths within
  +-MAX_LENGTH_MM (a prismatic joint's limits within +-MAX_TRAVEL_MM), angles within +-MAX_ANGLE_DEG, rounds (max_rounds, fault_round, a
  trajectory's rounds and period) at most MAX_ROUNDS, escapes at most MAX_ESCAPES, seeds at most
  MAX_SEED, sizes of 3-D obstacles at least MIN_SIZE_MM. The task schema states them (`momas schema`).
- MAX_SWEEP_RUNS: runs of one `momas sweep` (targets x fault cases x step triples x the values of
  each `--vary` field), refused before any run is listed.
- The YAML of user files (momas.input_files.load_yaml): no anchors or aliases (a few kB of them
  expand to billions of nodes), no duplicate keys, nesting at most MAX_YAML_DEPTH deep, integers
  at most MAX_INTEGER_DIGITS digits.

Errors are InvalidInput("field", "why, the limit"): exit 2 on the command line, 413 / 422 on the web.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from momas.errors import InvalidInput, must_be

MAX_OBSTACLES = 500
MAX_JOINTS = 512
MAX_TRAJECTORY_SAMPLES = 200_000  # about 30 MB of JSON for a 6-joint arm
DEFAULT_MAX_FILE_BYTES = 256 * 1024  # YAML parses at roughly 100 KB a second: a few seconds at most
MAX_FILE_BYTES_ENV = "MOMAS_MAX_FILE_BYTES"
DEFAULT_MAX_BODY_BYTES = 1024 * 1024
DEFAULT_MAX_RUNNING_TASKS = 20  # momas serve --max-tasks: the page has one live connection whatever the count
MAX_WEB_ROUNDS = 20_000  # max_rounds of a web task (the CLI has no cap); bounds a task's memory, and pace x time
MAX_JSON_DEPTH = 32
MAX_SWEEP_RUNS = 100_000  # the thesis sweep has 405; at a few runs a second per core, about a day on 2 cores
MAX_YAML_DEPTH = 32  # the shipped files nest 4 deep
MAX_INTEGER_DIGITS = 30  # every bounded integer below has fewer (a seed: 20)

MAX_LENGTH_MM = 100_000.0  # 100 m: positions, link lengths, steps, tolerances, footprints (mm); weights (mm/deg)
MAX_TRAVEL_MM = 1_000_000.0  # 1 km: a prismatic joint's limits (momas export writes a mobile base as two of +-1000 m)
MAX_ANGLE_DEG = 36_000.0  # 100 turns: angles and joint limits (deg; 628 rad)
MAX_ROUNDS = 10_000_000  # a round limit and every count of rounds
MAX_ESCAPES = 1_000_000  # restarts from local minima (each costs at least a round)
MAX_SEED = 2 ** 64 - 1  # numpy's seeds are unsigned 64-bit
MIN_SIZE_MM = 0.001  # 1 um: the smallest 3-D obstacle dimension (a denormal one breaks the distance queries)


def max_file_bytes() -> int:
    """The largest file momas reads (bytes): $MOMAS_MAX_FILE_BYTES, default DEFAULT_MAX_FILE_BYTES."""
    text = os.environ.get(MAX_FILE_BYTES_ENV)
    if text is None:
        return DEFAULT_MAX_FILE_BYTES
    if not text.isascii() or not text.isdigit() or int(text) < 1:
        raise must_be(MAX_FILE_BYTES_ENV, "an integer >= 1 (bytes)", f"{text!r}")
    return int(text)


def file_too_large(field: str, path: str | Path, limit: int, error: type[InvalidInput] = InvalidInput) -> InvalidInput:
    """The error for a file over the size limit, naming the field, the file and how to raise the limit."""
    return error(field, f"{path} is larger than the limit of {limit} bytes "
                 f"(set {MAX_FILE_BYTES_ENV} to raise it)")


def check_file_size(field: str, path: str | Path) -> None:
    """Refuse a regular file larger than max_file_bytes() before a library reads it whole."""
    limit = max_file_bytes()
    if Path(path).stat().st_size > limit:
        raise file_too_large(field, path, limit)


def json_depth_exceeds(text: bytes, max_depth: int = MAX_JSON_DEPTH) -> bool:
    """True if the JSON document `text` nests arrays and objects deeper than `max_depth`: the
    brackets outside strings, counted before any parser recurses into the document."""
    depth = 0
    for bracket in _STRING.sub(b"", text).translate(None, _NOT_BRACKETS):
        depth += 1 if bracket in b"[{" else -1
        if depth > max_depth:
            return True
    return False


_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"')
_NOT_BRACKETS = bytes(b for b in range(256) if b not in b"[]{}")
