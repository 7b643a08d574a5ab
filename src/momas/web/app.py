"""The FastAPI application of `momas serve`: the JSON API (OpenAPI at /docs) and the page.

Every file the API sends is found by a task or sweep id (and a name from a fixed list or from the
sweep folder's own listing); no request names a path. The page and its libraries (three.js, uPlot,
and Swagger UI and ReDoc for /docs and /redoc) are served from the package (static/, static/vendor/
built from npm by the Makefile): no CDN. Responses over 1 kB are gzipped (not the event streams);
the static files carry an ETag and `Cache-Control: no-cache` (the browser keeps them and asks again
each load: 304, no body, while the file is unchanged).
"""

from __future__ import annotations

import asyncio
import json
from contextlib import asynccontextmanager
from importlib import resources
from pathlib import Path

from fastapi import Body, FastAPI, Header, HTTPException, Query, Request, WebSocket
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response, StreamingResponse
from fastapi.staticfiles import StaticFiles
from starlette.middleware.gzip import GZipMiddleware

from momas import __version__
from momas.errors import InvalidInput, field_parts
from momas.limits import DEFAULT_MAX_BODY_BYTES, DEFAULT_MAX_RUNNING_TASKS, MAX_WEB_ROUNDS
from momas.present.run_figures import FIGURE_FORMATS, RUN_FIGURES
from momas.robot.catalog import BUILTIN_ROBOTS, DEFAULT_ROBOT, load_robot
from momas.scenarios import THESIS_SCENARIOS, thesis_scenario
from momas.schema import task_json_schema
from momas.web.body_limits import BodyLimits
from momas.web.download_names import download_name
from momas.web.examples import example_files
from momas.web.live import LIVE_ROWS_PER_UPDATE, UPDATE_PERIOD_S, LiveHub
from momas.web.recorder import SNIFFER_ROUNDS
from momas.web.scene import robot_geometry
from momas.web.schemas import (TASK_BODY_SCHEMA, WEB_TASK_SCHEMA, FaultBody, PaceBody, SweepBody, SweepCreated,
                               SweepStatus, TaskControls, TaskCreated, TaskStatus, TaskSummary, parse_task_body)
from momas.web.security import (REPORT_CSP, SecurityMiddleware, add_docs_pages, allowed_host_names,
                                content_security_policy, inline_script_hashes)
from momas.web.sweeps import ACTIVE, SweepManager, check_sweep_options, sweep_choices_json
from momas.web.task_outputs import add_output_routes
from momas.web.task_store import TaskStore
from momas.web.tasks import (TRAJECTORY_ROWS, TaskFinished, TaskGone, TaskManager, TaskNotPaused,
                             TaskRunning, TooManyTasks, rows_payload)

STATIC = Path(str(resources.files("momas.web").joinpath("static")))
SNIFFER_WINDOW_ROUNDS = 50
GZIP_MIN_BYTES = 1000
FIGURE_TYPES = {"png": "image/png", "svg": "image/svg+xml"}
STATIC_CACHE = {"Cache-Control": "no-cache"}  # keep, revalidate by ETag on each load


def create_app(data_dir: Path, max_tasks: int = DEFAULT_MAX_RUNNING_TASKS, host: str = "127.0.0.1",
               allowed_hosts: tuple[str, ...] = (), keep_tasks: int | None = None,
               max_body_bytes: int = DEFAULT_MAX_BODY_BYTES) -> FastAPI:
    """The app; `data_dir` is the only folder it writes to (ended tasks in tasks/, sweeps in sweeps/),
    `max_tasks` the running-task limit, `keep_tasks` the ended tasks kept (None: all; task_store.py);
    `host` (the bind address), loopback's names and `allowed_hosts` the Host names it answers
    (security.py); `max_body_bytes` the largest request body (413 beyond; momas.limits)."""
    data_dir = Path(data_dir)
    data_dir.mkdir(parents=True, exist_ok=True)
    tasks = TaskManager(TaskStore(data_dir / "tasks", keep_tasks), max_tasks)
    sweeps = SweepManager(data_dir)
    live = LiveHub()

    @asynccontextmanager
    async def lifespan(_app):
        yield
        tasks.stop_all()
        sweeps.terminate_all()

    app = FastAPI(title="momas", version=__version__, lifespan=lifespan,
                  description="Multi-agent Contract-Net controller for mobile manipulators: run tasks, watch them "
                              "live, inject faults, sniff the ACL messages, run the footstep sweep.",
                  docs_url=None, redoc_url=None)  # add_docs_pages: the same pages, with their own CSP
    page_csp = content_security_policy(script_src=inline_script_hashes((STATIC / "index.html").read_text()))
    app.add_middleware(SecurityMiddleware, allowed_hosts=allowed_host_names(host, allowed_hosts), csp=page_csp)
    add_docs_pages(app)
    app.state.tasks, app.state.sweeps = tasks, sweeps
    app.add_middleware(BodyLimits, max_bytes=max_body_bytes)
    app.add_middleware(GZipMiddleware, minimum_size=GZIP_MIN_BYTES)  # text/event-stream is never compressed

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

    def find_task(task_id: str):
        try:
            return tasks.get(task_id)
        except TaskGone as exc:
            raise HTTPException(410, exc.args[0]) from None
        except KeyError:
            raise HTTPException(404, f"no task {task_id!r}") from None

    def find_sweep(sweep_id: str):
        try:
            return sweeps.get(sweep_id)
        except KeyError:
            raise HTTPException(404, f"no sweep {sweep_id!r}") from None

    def finished(task):
        if not task.has_result():
            raise HTTPException(409, f"task {task.id} is {task.state}: no result yet")
        return task

    @app.get("/", include_in_schema=False)
    async def index():
        return FileResponse(STATIC / "index.html", headers=STATIC_CACHE)

    @app.get("/api/health", tags=["app"])
    async def health():
        return {"status": "ok"}

    @app.get("/api/robot", tags=["app"], summary="A built-in robot's model for the 3-D view")
    async def robot(name: str = Query(DEFAULT_ROBOT, description=f"one of {', '.join(BUILTIN_ROBOTS)}")):
        if name not in BUILTIN_ROBOTS:
            raise HTTPException(404, f"name: must be one of {', '.join(BUILTIN_ROBOTS)}")
        return robot_geometry(load_robot(name))

    @app.get("/api/robots", tags=["app"], summary="The built-in robots (the names of `momas robots`)")
    async def robots():
        return [{"name": name, "description": load_robot(name).description} for name in BUILTIN_ROBOTS]

    @app.get("/api/scenarios", tags=["app"], summary="The five thesis scenarios")
    async def scenarios():
        return [{"scenario": s.number, "target": list(s.target_mm), "base": list(s.base), "joints": list(s.joints_deg)}
                for s in map(thesis_scenario, THESIS_SCENARIOS)]

    @app.get("/api/schema/task", tags=["app"],
             summary="The task schema (JSON Schema draft 2020-12): the fields of a task, as `momas schema --json`")
    async def task_schema():
        return task_json_schema()

    @app.get("/api/schema/task-body", tags=["app"],
             summary="What POST /api/tasks accepts (JSON Schema draft 2020-12): the task schema with a web task's "
                     f"defaults and ranges (max_iterations at most {MAX_WEB_ROUNDS}, its default; built-in robots)")
    async def task_body_schema():
        return WEB_TASK_SCHEMA

    @app.get("/api/examples", tags=["app"],
             summary="The scenario files shipped with momas (scenarios/examples), as task bodies for POST /api/tasks")
    async def examples():
        return example_files()

    @app.post("/api/tasks", status_code=201, response_model=TaskCreated, tags=["tasks"],
              responses={413: {"description": "body too large (momas.limits)"},
                         422: {"description": "invalid body (the message names the field)"},
                         429: {"description": "too many tasks running"}},
              openapi_extra={"requestBody": {"required": True,
                                             "content": {"application/json": {"schema": TASK_BODY_SCHEMA}}}})
    async def create_task(request: Request):
        """Start a task (the names of `momas run`, a TaskBody); it runs in the background. The body is
        validated and the task resolved in a worker thread: the event loop keeps answering."""
        raw = await request.body()
        try:
            task = await asyncio.to_thread(lambda: tasks.create(parse_task_body(raw, request.headers.get("content-type", ""))))
        except TooManyTasks as exc:
            raise HTTPException(429, str(exc)) from None
        return {"id": task.id, "number": task.number}

    @app.get("/api/tasks", response_model=list[TaskSummary], tags=["tasks"],
             summary="All tasks on the server, whoever started them, oldest first: running, ended, stored on disk")
    async def list_tasks():
        """Each task's list entry and request, without its result or states (GET /api/tasks/ID,
        /trajectory): the page's live connection (/api/live) sends the same entries."""
        return [{**t.list_entry(), "request": t.request_json()} for t in tasks.all()]

    @app.delete("/api/tasks/{task_id}", tags=["tasks"], responses={409: {"description": "the task is running"},
                                                                   410: {"description": "already deleted"}})
    async def delete_task(task_id: str):
        """Delete an ended task and its files (record, trace, trajectory); it answers 410 from then on."""
        try:
            tasks.delete(task_id)
        except TaskGone as exc:
            raise HTTPException(410, exc.args[0]) from None
        except KeyError:
            raise HTTPException(404, f"no task {task_id!r}") from None
        except TaskRunning as exc:
            raise HTTPException(409, str(exc)) from None
        live.poke()
        return {"id": task_id, "deleted": True}

    def control(task_id: str, action: str, *args):
        """Apply a simulator control (pause, resume, step, set_pace) to a running direct task."""
        task = find_task(task_id)
        try:
            getattr(task, action)(*args)
        except (TaskFinished, TaskNotPaused) as exc:
            raise HTTPException(409, str(exc)) from None
        live.poke()
        return {"id": task.id, "round": task.recorder.round, **task.controls()}

    controls = {"response_model": TaskControls, "tags": ["controls"],
                "responses": {409: {"description": "the task has ended (or, for step, is not paused)"},
                              422: {"description": "not the direct runtime"}}}

    @app.post("/api/tasks/{task_id}/pause", **controls)
    async def pause_task(task_id: str):
        """Hold the task at the next round it opens (its agents are not asked until resume or step)."""
        return control(task_id, "pause")

    @app.post("/api/tasks/{task_id}/resume", **controls)
    async def resume_task(task_id: str):
        """Go on at the task's pace."""
        return control(task_id, "resume")

    @app.post("/api/tasks/{task_id}/step", **controls)
    async def step_task(task_id: str):
        """Let a paused task run exactly one more round, then hold it again (409 if not paused)."""
        return control(task_id, "step")

    @app.post("/api/tasks/{task_id}/pace", **controls)
    async def pace_task(task_id: str, body: PaceBody = Body(...)):
        """Change the pace from the next round on: `{"rounds_per_s": 50}`, or null for full speed."""
        return control(task_id, "set_pace", body.rounds_per_s)

    @app.websocket("/api/live")
    async def live_updates(websocket: WebSocket):
        """The page's one live connection (web/live.py): every task's list entry and console, the
        shown task's views."""
        await live.serve(websocket, tasks)

    @app.get("/api/tasks/{task_id}", response_model=TaskStatus, tags=["tasks"])
    async def get_task(task_id: str):
        """The task's state, and the JSON of `momas run --json` when done."""
        return find_task(task_id).status()

    @app.post("/api/tasks/{task_id}/stop", tags=["tasks"], responses={409: {"description": "the task has ended"}})
    async def stop_task(task_id: str):
        """End the task when the next round opens (status "stopped")."""
        task = find_task(task_id)
        try:
            task.stop()
        except TaskFinished as exc:
            raise HTTPException(409, str(exc)) from None
        live.poke()
        return {"id": task.id, "stopping": True}

    @app.post("/api/tasks/{task_id}/faults", tags=["tasks"], responses={409: {"description": "the task has ended"}})
    async def break_part(task_id: str, body: FaultBody):
        """Break a joint or the base in the middle of the run (from the next round on)."""
        task = find_task(task_id)
        try:
            task.break_part(body.part, body.silent)
        except TaskFinished as exc:
            raise HTTPException(409, str(exc)) from None
        return {"id": task.id, "part": body.part}

    @app.get("/api/tasks/{task_id}/agents", tags=["tasks"], summary="The agents panel")
    async def agents(task_id: str):
        return find_task(task_id).recorder.agents_snapshot()

    def sniffer_window(first_round: int, last_round: int | None) -> int:
        last = first_round + SNIFFER_WINDOW_ROUNDS - 1 if last_round is None else last_round
        if last < first_round or last - first_round >= SNIFFER_WINDOW_ROUNDS:
            raise HTTPException(422, f"last_round: must be within first_round..first_round + {SNIFFER_WINDOW_ROUNDS - 1}")
        return last

    @app.get("/api/tasks/{task_id}/messages", tags=["tasks"], summary="The sniffer: ACL messages of a window of rounds")
    async def messages(task_id: str, first_round: int = Query(1, ge=0),
                       last_round: int | None = Query(None, ge=0)):
        task = find_task(task_id)
        last = sniffer_window(first_round, last_round)
        first_kept, last_kept = task.recorder.rounds_logged()
        return {"first_round": first_round, "last_round": last, "rounds_logged": [first_kept, last_kept],
                "messages": task.recorder.messages(first_round, last)}

    @app.get("/api/tasks/{task_id}/sniff.jsonl", tags=["downloads"],
             summary="The ACL messages of a window of rounds as the lines of `momas run --sniff` (JSON lines)")
    async def sniff(task_id: str, first_round: int = Query(1, ge=0), last_round: int | None = Query(None, ge=0)):
        task = find_task(task_id)
        last = sniffer_window(first_round, last_round)
        return Response(task.recorder.sniff_text(first_round, last), media_type="application/x-ndjson",
                        headers={"Content-Disposition":
                                 f'attachment; filename="momas-{task.id}-sniff-rounds-{first_round}-{last}.jsonl"'})

    @app.get("/api/tasks/{task_id}/sniff-run.jsonl", tags=["downloads"],
             summary="Every ACL message kept of a task (the whole run, or its last "
                     f"{SNIFFER_ROUNDS} rounds) as the lines of `momas run --sniff` (JSON lines; `momas sniff` reads them)")
    async def sniff_run(task_id: str):
        task = find_task(task_id)
        first, last = task.recorder.rounds_logged()
        if last == 0:
            raise HTTPException(404, f"task {task.id} has no message kept (a task's messages are not stored on disk)")
        text = await asyncio.to_thread(task.recorder.sniff_text, first, last)
        return Response(text, media_type="application/x-ndjson", headers={
            "Content-Disposition": f'attachment; filename="momas-{task.id}-sniff-rounds-{first}-{last}.jsonl"'})

    @app.get("/api/tasks/{task_id}/trajectory", tags=["tasks"],
             summary=f"States for the 3-D view and the plots (at most {TRAJECTORY_ROWS}, evenly thinned)")
    async def trajectory(task_id: str):
        task = find_task(task_id)
        return await asyncio.to_thread(task.trajectory)

    @app.get("/api/tasks/{task_id}/world", tags=["tasks"],
             summary="What the 3-D view draws besides the robot: obstacles, base footprint, a moving target's path")
    async def world(task_id: str):
        return find_task(task_id).world()

    @app.get("/api/tasks/{task_id}/events", tags=["tasks"], summary="Live updates (server-sent events)")
    async def events(task_id: str, last_event_id: str | None = Header(None)):
        """`update` events at most 10 a second (new states, agents, console), then one `done` event.

        Each event's id says how many states and console lines were sent; a client that reconnects
        (Last-Event-ID) resumes from there.
        """
        task = find_task(task_id)
        return StreamingResponse(event_stream(task, *resume_point(last_event_id)), media_type="text/event-stream",
                                 headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"})

    @app.get("/api/tasks/{task_id}/trace.tsv", tags=["downloads"], summary="The trace (TSV) of a finished task")
    async def trace(task_id: str):
        task = find_task(task_id)
        return Response(finished(task).trace_tsv(), media_type="text/tab-separated-values",
                        headers={"Content-Disposition": f'attachment; filename="{download_name(task, "trace", "tsv")}"'})

    @app.get("/api/tasks/{task_id}/result.json", tags=["downloads"],
             summary="The result of a finished task: the JSON of `momas run --json`")
    async def result_json(task_id: str):
        task = finished(find_task(task_id))
        return Response(json.dumps(task.status()["result"], indent=2) + "\n", media_type="application/json",
                        headers={"Content-Disposition": f'attachment; filename="{download_name(task, "result", "json")}"'})

    @app.get("/api/tasks/{task_id}/figures/{name}.{fmt}", tags=["downloads"],
             summary=f"A figure of a finished task: {', '.join(RUN_FIGURES)}, as {' or '.join(FIGURE_FORMATS)}")
    async def figure(task_id: str, name: str, fmt: str):
        task = find_task(task_id)
        if name not in RUN_FIGURES:
            raise HTTPException(404, f"name: must be one of {', '.join(RUN_FIGURES)}")
        if fmt not in FIGURE_FORMATS:
            raise HTTPException(404, f"format: must be one of {', '.join(FIGURE_FORMATS)}")
        data = await asyncio.to_thread(finished(task).figure_file, name, fmt)
        return Response(data, media_type=FIGURE_TYPES[fmt],
                        headers={"Content-Disposition": f'attachment; filename="{download_name(task, name, fmt)}"'})

    add_output_routes(app, find_task, finished, tasks.store.folder)  # .../outputs/{name}: web/task_outputs.py

    @app.get("/api/sweeps/options", tags=["sweeps"], summary="The options of a sweep (those of `momas sweep`)")
    async def sweep_options():
        return sweep_choices_json()

    @app.post("/api/sweeps", status_code=201, response_model=SweepCreated, tags=["sweeps"],
              responses={429: {"description": "a sweep is already running"}})
    async def create_sweep(body: SweepBody = Body(SweepBody())):  # optional: SweepBody's defaults, one schema
        """Run `momas sweep` with these options, then `momas report`, in a folder of the app's data folder."""
        options = body.model_dump(exclude_none=True)
        await asyncio.to_thread(check_sweep_options, options)  # InvalidInput: 422 naming the field
        try:
            return {"id": sweeps.create(options).id}
        except RuntimeError as exc:
            raise HTTPException(429, str(exc)) from None

    @app.post("/api/sweeps/{sweep_id}/cancel", response_model=SweepStatus, tags=["sweeps"],
              responses={409: {"description": "the sweep has ended"}})
    async def cancel_sweep(sweep_id: str):
        """Stop a running sweep or its report (the runs done stay in its folder)."""
        sweep = find_sweep(sweep_id)
        if sweep.state not in ACTIVE:
            raise HTTPException(409, f"sweep {sweep_id} is {sweep.state}: nothing to cancel")
        await asyncio.to_thread(sweep.cancel)
        return sweep.status()

    @app.get("/api/sweeps", tags=["sweeps"], response_model=list[SweepStatus])
    async def list_sweeps():
        """Every sweep of the data folder, oldest first (those of earlier servers too)."""
        return [s.status() for s in sweeps.all()]

    @app.get("/api/sweeps/{sweep_id}", response_model=SweepStatus, tags=["sweeps"])
    async def get_sweep(sweep_id: str):
        return find_sweep(sweep_id).status()

    @app.get("/api/sweeps/{sweep_id}/report.html", tags=["sweeps"])
    async def sweep_report(sweep_id: str):
        path = find_sweep(sweep_id).report_path()
        if path is None:
            raise HTTPException(404, "the report is not written yet")
        return FileResponse(path, media_type="text/html", headers={"Content-Security-Policy": REPORT_CSP})

    @app.get("/api/sweeps/{sweep_id}/figures/{name}", tags=["sweeps"])
    async def sweep_figure(sweep_id: str, name: str):
        path = find_sweep(sweep_id).figure_path(name)
        if path is None:
            raise HTTPException(404, f"no figure {name!r} in this sweep")
        return FileResponse(path, media_type=FIGURE_TYPES[path.suffix[1:]])

    app.mount("/static", RevalidatedStaticFiles(directory=STATIC), name="static")
    return app


class RevalidatedStaticFiles(StaticFiles):
    """Starlette's static files (ETag, Last-Modified, 304 on If-None-Match) with STATIC_CACHE."""

    def file_response(self, *args, **kwargs):
        response = super().file_response(*args, **kwargs)
        response.headers.update(STATIC_CACHE)
        return response


def resume_point(last_event_id: str | None) -> tuple[int, int]:
    """(states, console lines) already sent, from a Last-Event-ID "rows:console" (0, 0 if none)."""
    try:
        rows, console = (int(v) for v in (last_event_id or "").split(":"))
        return max(rows, 0), max(console, 0)
    except ValueError:
        return 0, 0


async def event_stream(task, sent_rows: int = 0, sent_console: int = 0):
    """Server-sent events for one client: throttled updates; the final state is always sent."""
    target = task.target_mm
    while True:
        finished = task.finished.is_set()
        if finished:
            break
        # Agents first, then states: the states sent are never older than the agents panel's view.
        round_no, agents = task.recorder.round, task.recorder.agents_snapshot()
        rows = await asyncio.to_thread(rows_payload, task, sent_rows, LIVE_ROWS_PER_UPDATE)
        console = task.recorder.console_since(sent_console)
        sent_rows, sent_console = rows["next"], sent_console + len(console)
        yield _event("update", f"{sent_rows}:{sent_console}", {
            "state": task.state, "round": round_no, "target_mm": target, "rows": rows, "agents": agents,
            "console": console, "rounds_logged": task.recorder.rounds_logged()})
        await asyncio.sleep(UPDATE_PERIOD_S)
    yield _event("done", f"{sent_rows}:{sent_console}", {
        **task.status(), "target_mm": target, "agents": task.recorder.agents_snapshot(),
        "console": task.recorder.console_since(sent_console), "rounds_logged": task.recorder.rounds_logged()})


def _event(name: str, event_id: str, data: dict) -> str:
    return f"event: {name}\nid: {event_id}\ndata: {json.dumps(data, separators=(',', ':'))}\n\n"
