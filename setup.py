"""The build's one addition to pyproject.toml: a wheel must carry the web app's browser libraries.

They are copied from npm into src/momas/web/static/vendor by `make vendor` (gitignored); a wheel
built without them would serve a page whose three.js and uPlot imports answer 404. An editable
install (`make`) builds no wheel and is not checked.
"""

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

VENDOR = Path(__file__).resolve().parent / "src" / "momas" / "web" / "static" / "vendor"


class BuildPyWithVendor(build_py):
    def run(self):
        if not getattr(self, "editable_mode", False) and not any(VENDOR.glob("*.js")):
            raise SystemExit(f"momas build: {VENDOR} has no browser libraries: run `make vendor` (npm) first")
        super().run()


setup(cmdclass={"build_py": BuildPyWithVendor})
