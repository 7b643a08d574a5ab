"""The browser libraries the web app serves from static/vendor/ (built by `make vendor` from npm,
gitignored): which ones the page and the API docs pages import, and which of them are missing.

`momas serve` refuses to start without them (a page without three.js and uPlot is a dead page)."""

from __future__ import annotations

import re
from pathlib import Path

VENDOR_URL = "/static/vendor/"
# The API docs pages' viewers (security.add_docs_pages), which index.html does not name.
DOCS_VIEWER_FILES = ("swagger-ui-bundle.js", "swagger-ui.css", "redoc.standalone.js")
BUILD_HINT = "build them with `make vendor` (npm) in the source folder, or install momas from its wheel"

_VENDOR_REF = re.compile(re.escape(VENDOR_URL) + r"([\w.\-]+)")
_RELATIVE_IMPORT = re.compile(r'''\bfrom\s*["']\./([\w.\-]+)["']''')  # three.module.js -> ./three.core.js


def vendor_files(static_dir: Path) -> list[str]:
    """Every file of static_dir/vendor that the page (index.html, then the vendor modules' relative
    imports, followed) and the API docs pages load, in a stable order."""
    vendor = static_dir / "vendor"
    pending = [*_VENDOR_REF.findall((static_dir / "index.html").read_text()), *DOCS_VIEWER_FILES]
    found: list[str] = []
    while pending:
        name = pending.pop(0)
        if name in found:
            continue
        found.append(name)
        path = vendor / name
        if name.endswith(".js") and path.is_file():
            pending.extend(_RELATIVE_IMPORT.findall(path.read_text(errors="replace")))
    return found


def missing_vendor_files(static_dir: Path) -> list[str]:
    """The files of vendor_files(static_dir) that are not there."""
    return [name for name in vendor_files(static_dir) if not (static_dir / "vendor" / name).is_file()]
