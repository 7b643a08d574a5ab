"""The one-line error of a missing extra (momas.optional), against pyproject.toml's extras."""

import tomllib
from pathlib import Path

from momas.optional import COMMAND_EXTRAS, MODULE_EXTRAS, missing_extra

EXTRAS = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())["project"]["optional-dependencies"]


def test_every_extra_named_is_one_of_pyproject():
    assert set(MODULE_EXTRAS.values()) | set(COMMAND_EXTRAS.values()) <= set(EXTRAS) - {"all", "dev"}


def test_a_missing_package_of_an_extra_names_the_command_s_extra():
    error = missing_extra("serve", ModuleNotFoundError("No module named 'matplotlib.figure'", name="matplotlib.figure"))
    assert str(error) == "momas serve needs the web extra: pip install 'momas[web]'" and error.exit_code == 2
    error = missing_extra("run", ModuleNotFoundError("No module named 'spade'", name="spade"))
    assert str(error) == "momas run needs the spade extra: pip install 'momas[spade]'"


def test_a_missing_module_outside_the_extras_is_not_hidden():
    assert missing_extra("run", ModuleNotFoundError("No module named 'momas.nowhere'", name="momas.nowhere")) is None
    assert missing_extra("serve", ImportError("cannot import name 'x'")) is None
