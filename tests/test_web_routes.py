"""The web app's routes, listed: every URL the app answers, each operation's responses in the
OpenAPI document (/openapi.json), and the pages outside it. Written from what `momas serve` served
before create_app was split into routers (web/routes/): the split changes none of them."""

from __future__ import annotations

import pytest

from web_helpers import web_app, web_client

OK, UNPROCESSABLE = "200", "422"
# (method, path): the response codes of its OpenAPI operation, and its tag.
OPERATIONS = {
    ("GET", "/api/health"): ({OK}, "app"),
    ("GET", "/api/robot"): ({OK, UNPROCESSABLE}, "app"),
    ("GET", "/api/robots"): ({OK}, "app"),
    ("GET", "/api/scenarios"): ({OK}, "app"),
    ("GET", "/api/schema/task"): ({OK}, "app"),
    ("GET", "/api/schema/task-body"): ({OK}, "app"),
    ("GET", "/api/examples"): ({OK}, "app"),
    ("GET", "/api/tasks"): ({OK}, "tasks"),
    ("POST", "/api/tasks"): ({"201", "413", UNPROCESSABLE, "429"}, "tasks"),
    ("DELETE", "/api/tasks/{task_id}"): ({OK, "409", "410", UNPROCESSABLE}, "tasks"),
    ("GET", "/api/tasks/{task_id}"): ({OK, UNPROCESSABLE}, "tasks"),
    ("POST", "/api/tasks/{task_id}/pause"): ({OK, "409", UNPROCESSABLE}, "controls"),
    ("POST", "/api/tasks/{task_id}/resume"): ({OK, "409", UNPROCESSABLE}, "controls"),
    ("POST", "/api/tasks/{task_id}/step"): ({OK, "409", UNPROCESSABLE}, "controls"),
    ("POST", "/api/tasks/{task_id}/pace"): ({OK, "409", UNPROCESSABLE}, "controls"),
    ("POST", "/api/tasks/{task_id}/stop"): ({OK, "409", UNPROCESSABLE}, "tasks"),
    ("POST", "/api/tasks/{task_id}/faults"): ({OK, "409", UNPROCESSABLE}, "tasks"),
    ("GET", "/api/tasks/{task_id}/agents"): ({OK, UNPROCESSABLE}, "tasks"),
    ("GET", "/api/tasks/{task_id}/messages"): ({OK, UNPROCESSABLE}, "tasks"),
    ("GET", "/api/tasks/{task_id}/sniff.jsonl"): ({OK, UNPROCESSABLE}, "downloads"),
    ("GET", "/api/tasks/{task_id}/sniff-run.jsonl"): ({OK, UNPROCESSABLE}, "downloads"),
    ("GET", "/api/tasks/{task_id}/trajectory"): ({OK, UNPROCESSABLE}, "tasks"),
    ("GET", "/api/tasks/{task_id}/world"): ({OK, UNPROCESSABLE}, "tasks"),
    ("GET", "/api/tasks/{task_id}/trace.tsv"): ({OK, UNPROCESSABLE}, "downloads"),
    ("GET", "/api/tasks/{task_id}/result.json"): ({OK, UNPROCESSABLE}, "downloads"),
    ("GET", "/api/tasks/{task_id}/figures/{name}.{fmt}"): ({OK, UNPROCESSABLE}, "downloads"),
    ("GET", "/api/tasks/{task_id}/outputs/{name}"): ({OK, "404", UNPROCESSABLE}, "downloads"),
    ("GET", "/api/sweeps/options"): ({OK}, "sweeps"),
    ("GET", "/api/sweeps"): ({OK}, "sweeps"),
    ("POST", "/api/sweeps"): ({"201", UNPROCESSABLE, "429"}, "sweeps"),
    ("POST", "/api/sweeps/{sweep_id}/cancel"): ({OK, "409", UNPROCESSABLE}, "sweeps"),
    ("GET", "/api/sweeps/{sweep_id}"): ({OK, UNPROCESSABLE}, "sweeps"),
    ("GET", "/api/sweeps/{sweep_id}/report.html"): ({OK, UNPROCESSABLE}, "sweeps"),
    ("GET", "/api/sweeps/{sweep_id}/figures/{name}"): ({OK, UNPROCESSABLE}, "sweeps"),
}
# Outside the OpenAPI document: the page, the API viewers and the document itself, the live
# connection (a WebSocket), the page's files.
PAGES = {("GET", "/"), ("GET", "/docs"), ("GET", "/redoc"), ("GET", "/openapi.json")}
WEBSOCKETS = {"/api/live"}
MOUNTS = {"/static"}


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    return web_app(tmp_path_factory.mktemp("data"))


def test_the_openapi_document_lists_every_operation_with_its_responses(app):
    paths = app.openapi()["paths"]
    listed = {(method.upper(), path): (set(operation["responses"]), *operation["tags"])
              for path, item in paths.items() for method, operation in item.items()}
    assert listed == OPERATIONS


def routes(of) -> list:
    """The routes of a router, those of its included routers in their place (FastAPI 0.16x keeps an
    included router whole, as one route: its `original_router`; the app's routers have no prefix)."""
    flat = []
    for route in of.routes:
        included = getattr(route, "original_router", None)
        flat.extend(routes(included) if included is not None else [route])
    return flat


def test_the_app_answers_these_urls_and_no_other(app):
    from starlette.routing import Mount, WebSocketRoute

    http, websockets, mounts = set(), set(), set()
    for route in routes(app):
        if isinstance(route, Mount):
            mounts.add(route.path)
        elif isinstance(route, WebSocketRoute):
            websockets.add(route.path)
        else:
            http.update((method, route.path) for method in route.methods if method != "HEAD")
    assert http == set(OPERATIONS) | PAGES and websockets == WEBSOCKETS and mounts == MOUNTS


def test_the_removed_event_stream_answers_404(app):
    with web_client(app) as client:
        assert client.get("/api/tasks/000000000000/events").status_code == 404
