"""The wheel as a user gets it: built from this tree, installed (not editable) into a fresh venv
with the lock's packages, it serves every file the web page imports and reproduces the thesis."""

import json
import re
import subprocess
import urllib.request
import zipfile
from urllib.parse import urljoin

import pytest
from conftest import free_port
from fresh_venv import build_wheel, clean_env, fresh_venv, momas, thesis_result, truncated, wait_for_http

pytestmark = pytest.mark.slow

_ATTRIBUTE_URL = re.compile(r'<(?:link|script)\b[^>]*\b(?:href|src)="(/static/[^"]+)"')
_IMPORT_MAP = re.compile(r'<script type="importmap">(.*?)</script>', re.S)
_JS_IMPORT = re.compile(r'''(?:\bimport|\bexport)\b[^;'"]*?\bfrom\s*['"]([^'"]+)['"]|\bimport\s*['"]([^'"]+)['"]''')


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    return build_wheel(tmp_path_factory.mktemp("dist"))


@pytest.fixture(scope="module")
def wheel_bin(tmp_path_factory, wheel):
    return fresh_venv(tmp_path_factory.mktemp("wheel-install") / "venv", "all.txt", wheel)


def test_the_wheel_carries_the_browser_libraries_types_license_and_classifiers(wheel):
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        metadata = archive.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
    assert {"momas/py.typed", "momas/web/static/vendor/three.module.js", "momas/web/static/vendor/uPlot.esm.js"} <= names
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    for version in ("3.11", "3.12", "3.13"):
        assert f"Classifier: Programming Language :: Python :: {version}" in metadata
    assert "License-Expression: MIT" in metadata


def page_imports(base: str) -> dict[str, int]:
    """Every URL the page loads (index.html's links, scripts and import map, then each module's
    imports, followed transitively) -> its HTTP status."""
    html = urllib.request.urlopen(base).read().decode()
    import_map = json.loads(_IMPORT_MAP.search(html).group(1))["imports"]
    pending = [urljoin(base, url) for url in [*_ATTRIBUTE_URL.findall(html), *import_map.values()]]
    statuses: dict[str, int] = {}
    while pending:
        url = pending.pop()
        if url in statuses:
            continue
        try:
            with urllib.request.urlopen(url) as response:
                statuses[url], body = response.status, response.read().decode()
        except urllib.error.HTTPError as error:
            statuses[url], body = error.code, ""
        if url.endswith(".js"):
            for relative, bare in _JS_IMPORT.findall(body):
                spec = relative or bare
                pending.append(urljoin(base, import_map[spec]) if spec in import_map else urljoin(url, spec))
    return statuses


def test_momas_serve_serves_every_file_the_page_imports(wheel_bin, tmp_path):
    port = free_port()
    base = f"http://127.0.0.1:{port}/"
    server = subprocess.Popen([str(wheel_bin / "momas"), "serve", "--port", str(port), "--data", str(tmp_path / "data")],
                              cwd=tmp_path, env=clean_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_http(base, server)
        statuses = page_imports(base)
    finally:
        server.terminate()
        server.wait(timeout=30)
    vendor = {url.rsplit("/", 1)[1] for url in statuses if "/static/vendor/" in url}
    assert {"three.module.js", "three.core.js", "OrbitControls.js", "uPlot.esm.js", "uPlot.min.css"} <= vendor
    assert {url: status for url, status in statuses.items() if status != 200} == {}


def test_the_installed_wheel_gives_the_thesis_result(wheel_bin, tmp_path, annex_b):
    run = momas(wheel_bin, "run", "--scenario", "1", "--compat", "thesis", "--json", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert (result["iterations"], truncated(result["error_mm"])) == thesis_result(annex_b)
    location = subprocess.run([str(wheel_bin / "python"), "-c", "import momas; print(momas.__file__)"],
                              capture_output=True, text=True, check=True, cwd=tmp_path, env=clean_env()).stdout
    assert "site-packages" in location  # the wheel's copy, not this tree
