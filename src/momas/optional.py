"""Optional dependencies: the extras of pyproject.toml, and the one-line error a missing one gives.

Core (`pip install momas`) is the controller and the direct runtime. A command or option that
needs more imports it when it runs; `missing_extra` turns the ImportError of a package of an extra
into `momas serve needs the web extra: pip install 'momas[web]'` (the CLI prints it, exit code 2).
"""

from __future__ import annotations

import importlib
import importlib.util

from momas.errors import InvalidInput, MomasError

# The top-level module of each package of an extra -> that extra (pyproject.toml [project.optional-dependencies]).
MODULE_EXTRAS = {
    "spade": "spade", "slixmpp": "spade", "pyjabber": "spade", "greenlet": "spade",
    "fastapi": "web", "starlette": "web", "uvicorn": "web",
    "matplotlib": "experiments", "tqdm": "experiments", "dask": "experiments", "distributed": "experiments",
    "roboticstoolbox": "sim", "spatialmath": "sim", "mujoco": "sim", "pybullet": "sim", "yourdfpy": "sim",
    "rtbdata": "sim", "coal": "sim", "ruckig": "sim", "rosbags": "sim",
    "pandas": "notebook",
    "pink": "solvers", "pinocchio": "solvers", "mink": "solvers", "daqp": "solvers", "qpsolvers": "solvers",
    "ikpy": "solvers",
}
# A command's own extra, named rather than the extra of the module that happened to be missing
# (matplotlib is in both web and experiments).
COMMAND_EXTRAS = {
    "serve": "web", "agents": "spade", "sniff": "spade", "sweep": "experiments", "report": "experiments",
    "compare": "experiments", "evaluate": "experiments", "validate-fk": "sim",
}
PIP_NAMES = {"mujoco": "mujoco", "pybullet": "pybullet", "rtbdata": "rtb-data", "roboticstoolbox": "roboticstoolbox-python", "spatialmath": "spatialmath-python",
             "pink": "pin-pink", "pinocchio": "pin"}


class MissingExtra(MomasError):
    """A command needs an extra that is not installed (exit code 2)."""

    exit_code = 2


def missing_extra(command: str, error: ImportError) -> MissingExtra | None:
    """The one-line error for `error` raised by `momas COMMAND`, or None if the module that failed
    to import is not a package of an extra (a bug, not a missing install)."""
    module = (error.name or "").partition(".")[0]
    if module not in MODULE_EXTRAS:
        return None
    extra = COMMAND_EXTRAS.get(command, MODULE_EXTRAS[module])
    return MissingExtra(None, f"momas {command} needs the {extra} extra: pip install 'momas[{extra}]'")


def installed(module: str) -> bool:
    """`module` can be imported (found on the path; not imported)."""
    return importlib.util.find_spec(module) is not None


def require(module: str, field: str) -> None:
    """Fail with a one-line error naming `field` and the extra that installs `module` if it cannot be imported."""
    try:
        importlib.import_module(module)
    except ImportError:
        extra = MODULE_EXTRAS.get(module, "sim")
        raise InvalidInput(field, f"needs the Python package {PIP_NAMES.get(module, module)} "
                           f"(pip install 'momas[{extra}]')") from None
