"""Optional dependencies: the `sim` extra (roboticstoolbox-python, mujoco, pybullet) and the `notebook`
extra (pandas, matplotlib)."""

from __future__ import annotations

import importlib

from momas.errors import InvalidInput

PIP_NAMES = {"mujoco": "mujoco", "pybullet": "pybullet", "roboticstoolbox": "roboticstoolbox-python"}


def require(module: str, field: str, extra: str = "sim") -> None:
    """Fail with a one-line error naming `field` and the `extra` that installs `module` if it cannot be imported."""
    try:
        importlib.import_module(module)
    except ImportError:
        raise InvalidInput(f"{field}: needs the Python package {PIP_NAMES.get(module, module)} "
                           f"(pip install 'momas[{extra}]')") from None
