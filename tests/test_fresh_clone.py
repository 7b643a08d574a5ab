"""A fresh clone as a new user gets it: the tracked files only (no .venv, no node_modules, no
static/vendor/). `momas serve` before `make vendor` exits 2 with one line saying how to build the
page's libraries; after `make run` (the README's first command) it serves every file the page imports."""

from __future__ import annotations

import shutil
import subprocess
import urllib.request

import pytest
from conftest import free_port
from fresh_venv import INSTALL_TIMEOUT_S, ROOT, clean_env, wait_for_http
from test_install_wheel import page_imports

from momas.web.assets import DOCS_VIEWER_FILES, missing_vendor_files, vendor_files

STATIC = ROOT / "src" / "momas" / "web" / "static"


def test_the_vendor_check_names_every_library_the_page_imports_and_the_missing_ones(tmp_path):
    names = vendor_files(STATIC)
    # index.html's import map and stylesheet, three.module.js's own import, the API docs' viewers
    assert {"three.module.js", "three.core.js", "OrbitControls.js", "uPlot.esm.js", "uPlot.min.css",
            "swagger-ui-bundle.js", "swagger-ui.css", "redoc.standalone.js"} <= set(names)
    static = tmp_path / "static"
    (static / "vendor").mkdir(parents=True)
    shutil.copy(STATIC / "index.html", static)
    assert set(missing_vendor_files(static)) >= {"three.module.js", "uPlot.esm.js", "redoc.standalone.js"}
    for name in names:
        (static / "vendor" / name).write_text("")
    assert missing_vendor_files(static) == []


def tracked_copy(destination) -> None:
    """The files a clone of this tree would have (tracked and new files, none that .gitignore names)."""
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, listed):
        source = ROOT / name
        if source.is_file():
            (destination / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, destination / name)


def make(clone, *targets: str) -> None:
    proc = subprocess.run(["make", *targets], cwd=clone, capture_output=True, text=True, env=clean_env(),
                          timeout=INSTALL_TIMEOUT_S)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.slow  # a venv from the lock and npm ci in a copy of the tree
def test_make_run_then_momas_serve_gives_a_working_page_and_without_the_libraries_serve_says_how(tmp_path):
    clone = tmp_path / "clone"
    tracked_copy(clone)
    assert not (clone / "src/momas/web/static/vendor").exists()
    make(clone, ".venv/.installed")  # the venv only, as before `make run` built the libraries
    momas = clone / ".venv" / "bin" / "momas"
    refused = subprocess.run([str(momas), "serve", "--data", str(tmp_path / "data")], capture_output=True,
                             text=True, env=clean_env(), cwd=tmp_path, timeout=120)
    assert refused.returncode == 2 and refused.stdout == ""
    assert len(refused.stderr.strip().splitlines()) == 1 and "make vendor" in refused.stderr, refused.stderr
    assert "three.module.js" in refused.stderr
    make(clone, "run")
    port = free_port()
    base = f"http://127.0.0.1:{port}/"
    server = subprocess.Popen([str(momas), "serve", "--port", str(port), "--data", str(tmp_path / "data")],
                              cwd=tmp_path, env=clean_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_http(base, server)
        statuses = page_imports(base)
        for viewer in DOCS_VIEWER_FILES:  # the API docs pages' (/docs, /redoc)
            with urllib.request.urlopen(f"{base}static/vendor/{viewer}") as response:
                statuses[viewer] = response.status
    finally:
        server.terminate()
        server.wait(timeout=30)
    assert {url: status for url, status in statuses.items() if status != 200} == {}
