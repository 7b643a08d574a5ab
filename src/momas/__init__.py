"""momas: a multi-agent Contract-Net controller for mobile manipulators.

The few names a user needs (as `from mesa import Agent, Model`):

    >>> import momas
    >>> result = momas.run(scenario=1, compat="thesis")
    >>> result.status, result.iterations
    ('reached', 75)

`run` (momas.facade) takes the task schema's fields as keywords and returns a `RunResult`
(`.to_json()`, `.to_pandas()`, `.plot()`); `Controller(robot, **fields).solve(target_mm)` is the same
kept warm between targets; `TaskRequest` is the schema; `load_robot` gives a
`RobotModel` (`.fkine(q)`, `.to_rtb()`); `run_task` and `result_json` are the lower-level API
(momas.api). Surface units: mm, deg (mm for a prismatic joint), joints numbered from 1. The names
load on first use, so `import momas` stays light (no numpy, pydantic, SPADE, FastAPI or matplotlib).

Layers (dependencies point downwards only): CONTRIBUTING.md, checked by `lint-imports` (pyproject.toml).
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    "run": "momas.facade",
    "RunResult": "momas.facade",
    "Controller": "momas.facade",
    "TaskRequest": "momas.schema",
    "run_task": "momas.api",
    "result_json": "momas.result",
    "load_robot": "momas.robot.catalog",
    "RobotModel": "momas.robot.model",
    "RobotState": "momas.robot.state",
    "InvalidInput": "momas.errors",
}
__all__ = ["__version__", *_EXPORTS]  # __init__.pyi declares them for type checkers and editors


def __getattr__(name: str):
    """Import an exported name on first use (PEP 562)."""
    if name not in _EXPORTS:
        raise AttributeError(f"module 'momas' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})
