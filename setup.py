"""The build's one addition to pyproject.toml: a wheel must carry the web app's browser libraries.

They are copied from npm into src/momas/web/static/vendor by `make vendor` (gitignored; three.js
and uPlot minified by esbuild); a wheel built without them would serve a page whose three.js and
uPlot imports answer 404, and API docs (/docs, /redoc) without their viewers. An editable install
(`make`) builds no wheel and is not checked.
"""

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

VENDOR = Path(__file__).resolve().parent / "src" / "momas" / "web" / "static" / "vendor"
VENDOR_FILES = ("three.module.js", "three.core.js", "OrbitControls.js", "uPlot.esm.js", "uPlot.min.css",
                "swagger-ui-bundle.js", "swagger-ui.css", "redoc.standalone.js")
MINIFIED = ("three.core.js", "uPlot.esm.js")  # esbuild's output: a few long lines (three.module.js keeps its shaders')


class BuildPyWithVendor(build_py):
    def run(self):
        if not getattr(self, "editable_mode", False):
            missing = [name for name in VENDOR_FILES if not (VENDOR / name).is_file()]
            if missing:
                raise SystemExit(f"momas build: {VENDOR} lacks {', '.join(missing)}: run `make vendor` (npm) first")
            unminified = [name for name in MINIFIED if (VENDOR / name).read_bytes().count(b"\n") > 100]
            if unminified:
                raise SystemExit(f"momas build: {', '.join(unminified)} not minified: run `make vendor` (npm) again")
        super().run()


setup(cmdclass={"build_py": BuildPyWithVendor})
