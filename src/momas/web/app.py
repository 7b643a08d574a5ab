"""The FastAPI application of `momas serve`: the JSON API (OpenAPI at /docs) and the page.

Every file the API sends is found by a task or sweep id (and a name from a fixed list or from the
sweep folder's own listing); no request names a path. The page and its libraries (three.js, uPlot,
and Swagger UI and ReDoc for /docs and /redoc) are served from the package (static/, static/vendor/
built from npm by the Makefile): no CDN. Responses over 1 kB are gzipped. The routes are in
web/routes/, one module per resource; here the app is put together: its state, middleware, error
answers and routers.
"""

from __future__ import annotations

from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.middleware.gzip import GZipMiddleware

from momas import __version__
from momas.errors import InvalidInput, field_parts
from momas.limits import DEFAULT_MAX_BODY_BYTES, DEFAULT_MAX_RUNNING_TASKS
from momas.web.body_limits import BodyLimits
from momas.web.live import LiveHub
from momas.web.routes import catalog, downloads, pages, sweeps, task_views, tasks
from momas.web.routes.pages import STATIC, RevalidatedStaticFiles
from momas.web.routes.state import AppState
from momas.web.security import (SecurityMiddleware, add_docs_pages, allowed_host_names, content_security_policy,
                                inline_script_hashes)
from momas.web.sweeps import SweepManager
from momas.web.task_store import TaskStore
from momas.web.tasks import TaskManager

GZIP_MIN_BYTES = 1000
ROUTERS = (pages, catalog, tasks, task_views, downloads, sweeps)  # the order of the OpenAPI document's paths


def create_app(data_dir: Path, max_tasks: int = DEFAULT_MAX_RUNNING_TASKS, host: str = "127.0.0.1",
               allowed_hosts: tuple[str, ...] = (), keep_tasks: int | None = None,
               max_body_bytes: int = DEFAULT_MAX_BODY_BYTES) -> FastAPI:
    """The app; `data_dir` is the only folder it writes to (ended tasks in tasks/, sweeps in sweeps/),
    `max_tasks` the running-task limit, `keep_tasks` the ended tasks kept (None: all; task_store.py);
    `host` (the bind address), loopback's names and `allowed_hosts` the Host names it answers
    (security.py); `max_body_bytes` the largest request body (413 beyond; momas.limits)."""
    data_dir = Path(data_dir)
    data_dir.mkdir(parents=True, exist_ok=True)
    state = AppState(TaskManager(TaskStore(data_dir / "tasks", keep_tasks), max_tasks), SweepManager(data_dir),
                     LiveHub())

    @asynccontextmanager
    async def lifespan(_app):
        yield
        state.tasks.stop_all()
        state.sweeps.terminate_all()

    app = FastAPI(title="momas", version=__version__, lifespan=lifespan,
                  description="Multi-agent Contract-Net controller for mobile manipulators: run tasks, watch them "
                              "live, inject faults, sniff the ACL messages, run the footstep sweep.",
                  docs_url=None, redoc_url=None)  # add_docs_pages: the same pages, with their own CSP
    page_csp = content_security_policy(script_src=inline_script_hashes((STATIC / "index.html").read_text()))
    app.add_middleware(SecurityMiddleware, allowed_hosts=allowed_host_names(host, allowed_hosts), csp=page_csp)
    add_docs_pages(app)
    app.state.momas = state  # the routes' dependency (routes/state.py)
    app.add_middleware(BodyLimits, max_bytes=max_body_bytes)
    app.add_middleware(GZipMiddleware, minimum_size=GZIP_MIN_BYTES)

    @app.exception_handler(InvalidInput)
    async def invalid_input(_request: Request, exc: InvalidInput):
        loc = ["body", *(field_parts(exc.outermost) or ())]  # "obstacles[0].circle" -> obstacles, 0, circle
        return JSONResponse(status_code=422, content={"detail": [{"loc": loc, "msg": str(exc), "type": "value_error"}]})

    @app.exception_handler(RequestValidationError)
    async def bad_body(_request: Request, exc: RequestValidationError):
        errors = []
        for error in exc.errors():
            loc = [str(part) for part in error["loc"]]
            field = ".".join(loc[1:]) or "body"
            errors.append({"loc": loc, "msg": f"{field}: {error['msg']}", "type": error["type"]})
        return JSONResponse(status_code=422, content={"detail": errors})

    for router in ROUTERS:
        app.include_router(router.router)
    app.mount("/static", RevalidatedStaticFiles(directory=STATIC), name="static")
    return app
