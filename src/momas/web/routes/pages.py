"""The page (`/`) and its files (`/static`, from the package's static/ folder: no CDN).

The static files carry an ETag and `Cache-Control: no-cache`: the browser keeps them and asks
again each load (304, no body, while the file is unchanged). /docs and /redoc: web/security.py."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from fastapi import APIRouter
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

STATIC = Path(str(resources.files("momas.web").joinpath("static")))
STATIC_CACHE = {"Cache-Control": "no-cache"}  # keep, revalidate by ETag on each load

router = APIRouter()


@router.get("/", include_in_schema=False)
async def index():
    return FileResponse(STATIC / "index.html", headers=STATIC_CACHE)


class RevalidatedStaticFiles(StaticFiles):
    """Starlette's static files (ETag, Last-Modified, 304 on If-None-Match) with STATIC_CACHE."""

    def file_response(self, *args, **kwargs):
        response = super().file_response(*args, **kwargs)
        response.headers.update(STATIC_CACHE)
        return response
