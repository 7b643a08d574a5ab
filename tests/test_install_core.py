"""A core-only install (`pip install momas`, requirements/core.txt): the controller and the direct
runtime work, and a command needing an extra says which in one line (exit code 2)."""

import json
import subprocess

import pytest
from fresh_venv import build_wheel, clean_env, fresh_venv, momas, thesis_result, truncated

from momas.optional import COMMAND_EXTRAS, MODULE_EXTRAS

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def core_bin(tmp_path_factory):
    folder = tmp_path_factory.mktemp("core-install")
    return fresh_venv(folder / "venv", "core.txt", build_wheel(folder / "dist"))


def test_the_core_lock_installs_no_package_of_an_extra(core_bin, tmp_path):
    probe = ("import importlib.util, json, sys; "
             "print(json.dumps([m for m in sys.argv[1:] if importlib.util.find_spec(m)]))")
    found = subprocess.run([str(core_bin / "python"), "-c", probe, *MODULE_EXTRAS], capture_output=True,
                           text=True, check=True, cwd=tmp_path, env=clean_env())
    assert json.loads(found.stdout) == []


def test_scenario_1_gives_the_thesis_result_with_core_only(core_bin, tmp_path, annex_b):
    run = momas(core_bin, "run", "--scenario", "1", "--compat", "thesis", "--json", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert (result["iterations"], truncated(result["error_mm"])) == thesis_result(annex_b)


@pytest.mark.parametrize("args", [("serve",), ("agents", "--list"), ("compare",),
                                  ("run", "--scenario", "1", "--runtime", "spade")])
def test_a_command_needing_an_extra_says_which_in_one_line(core_bin, tmp_path, args):
    extra = COMMAND_EXTRAS.get(args[0], "spade")
    run = momas(core_bin, *args, cwd=tmp_path)
    assert (run.returncode, run.stderr) == (2, f"momas {args[0]} needs the {extra} extra: pip install 'momas[{extra}]'\n")
    assert run.stdout == ""
