"""Optional dependencies (the `sim` extra: roboticstoolbox-python, mujoco, pybullet)."""

from __future__ import annotations

import importlib

from momas.errors import InvalidInput

PIP_NAMES = {"mujoco": "mujoco", "pybullet": "pybullet"}


def require(module: str, field: str) -> None:
    """Fail with a one-line error naming `field` if `module` cannot be imported."""
    try:
        importlib.import_module(module)
    except ImportError:
        raise InvalidInput(f"{field}: needs the Python package {PIP_NAMES.get(module, module)} "
                           f"(pip install 'momas[sim]')") from None
