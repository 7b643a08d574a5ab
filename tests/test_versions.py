"""`momas bench --json` records the versions it ran with (read here from the packages themselves)."""

import json
import platform

import numpy
import pytest
from conftest import momas_in_process

from momas import __version__
from momas.versions import software_versions, xmpp_server_version


def test_bench_json_records_momas_python_numpy_and_spade():
    import spade

    proc = momas_in_process("bench", "--json", "--repeats", "1")
    assert proc.returncode == 0, proc.stderr
    versions = json.loads(proc.stdout)["versions"]
    assert {k: versions[k] for k in ("momas", "python", "numpy", "spade")} == {
        "momas": __version__, "python": platform.python_version(), "numpy": numpy.__version__,
        "spade": spade.__version__}
    assert "xmpp_server" not in versions  # the direct runtime uses none


def test_the_xmpp_server_is_named_with_its_version():
    import subprocess
    from shutil import which

    if which("prosodyctl") is None or which("dpkg-query") is None:
        pytest.skip("Prosody is not installed from a Debian package here")
    about = subprocess.run(["prosodyctl", "about"], capture_output=True, text=True, timeout=30).stdout
    version = about.splitlines()[0].removeprefix("Prosody ").strip()  # "Prosody 0.12.3"
    named = software_versions("prosody")["xmpp_server"]
    assert named.startswith(f"prosody {version}")  # the Debian package's version: 0.12.3-1+deb12u1
    assert xmpp_server_version("no-such-server") is None


def test_a_package_that_is_not_installed_has_no_version():
    from momas.versions import _package

    assert _package("numpy") == numpy.__version__
    assert _package("momas-no-such-distribution") is None  # an extra left out: not named, no error
