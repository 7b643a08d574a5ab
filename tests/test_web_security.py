"""The web app against other web sites (docs/security.md): Host check, cross-site requests, headers."""

from __future__ import annotations

import base64
import hashlib
from html.parser import HTMLParser
from importlib import resources
from pathlib import Path

import pytest

from web_helpers import client, web_app, web_client  # noqa: F401 (client: a fixture)

STATIC_DIR = Path(str(resources.files("momas.web").joinpath("static")))  # momas.web.routes.pages.STATIC, without its imports

HEADERS = {"x-content-type-options": "nosniff", "x-frame-options": "DENY", "referrer-policy": "no-referrer"}
FORM = {"Content-Type": "application/x-www-form-urlencoded", "Origin": "http://evil.example",
        "Sec-Fetch-Site": "cross-site"}


@pytest.mark.parametrize("host", ["evil.example", "evil.example:8000", "127.0.0.1.evil.example", ""])
def test_a_host_that_is_not_ours_gets_421(client, host):
    for path in ("/", "/api/health", "/api/tasks"):
        response = client.get(path, headers={"Host": host})
        assert response.status_code == 421 and response.json()["detail"].startswith("host: "), (path, host)


@pytest.mark.parametrize("host", ["127.0.0.1:8000", "localhost:8000", "LOCALHOST", "[::1]:8000", "127.0.0.1"])
def test_loopback_names_are_served(client, host):
    assert client.get("/api/health", headers={"Host": host}).status_code == 200


def test_the_bind_address_and_allowed_hosts_are_served(tmp_path):
    from fastapi.testclient import TestClient

    app = web_app(tmp_path, host="192.168.1.5", allowed_hosts=("robot.lan",))
    with TestClient(app) as c:
        for host in ("192.168.1.5:8000", "robot.lan:8000", "robot.lan", "127.0.0.1:8000"):
            assert c.get("/api/health", headers={"Host": host}).status_code == 200, host
        assert c.get("/api/health", headers={"Host": "testserver"}).status_code == 421


@pytest.mark.parametrize("path", ["/api/sweeps", "/api/tasks"])
@pytest.mark.parametrize("headers, status", [
    (FORM, 403),  # a form on another site, in a browser that says so
    ({"Content-Type": "application/x-www-form-urlencoded", "Origin": "http://evil.example"}, 403),  # Origin only
    ({"Content-Type": "text/plain", "Origin": "http://127.0.0.1:3000"}, 403),  # another port is another origin
    ({"Content-Type": "application/json", "Sec-Fetch-Site": "same-site"}, 403),  # a sibling site's script
    ({"Content-Type": "application/x-www-form-urlencoded"}, 415),  # a browser that sends neither
    ({"Content-Type": "text/plain"}, 415),
    ({"Content-Type": "multipart/form-data; boundary=x"}, 415),
    ({"Content-Type": ""}, 415),
])
def test_a_cross_site_post_is_refused_and_starts_nothing(client, path, headers, status):
    response = client.post(path, content=b'{"scenario": 1}', headers=headers)
    assert response.status_code == status, response.text
    assert client.get("/api/sweeps").json() == [] and client.get("/api/tasks").json() == []


def test_the_pages_own_requests_are_accepted(client):
    same_origin = {"Origin": "http://127.0.0.1", "Sec-Fetch-Site": "same-origin", "Content-Type": "application/json"}
    response = client.post("/api/tasks", json={"scenario": 1, "max_rounds": 5}, headers=same_origin)
    assert response.status_code == 201, response.text
    charset = {**same_origin, "Content-Type": "application/json; charset=utf-8"}
    assert client.post("/api/tasks", content=b'{"scenario": 1, "max_rounds": 5}', headers=charset).status_code == 201


class _InlineScripts(HTMLParser):
    def __init__(self):
        super().__init__()
        self.scripts, self._inline = [], False

    def handle_starttag(self, tag, attrs):
        self._inline = tag == "script" and "src" not in dict(attrs)

    def handle_data(self, data):
        if self._inline:
            self.scripts.append(data)
            self._inline = False


def test_every_response_has_the_security_headers(client):
    for response in (client.get("/"), client.get("/api/health"), client.get("/static/app.js"),
                     client.get("/api/tasks/nope"), client.get("/api/health", headers={"Host": "evil.example"}),
                     client.post("/api/sweeps", headers=FORM), client.get("/docs"), client.get("/openapi.json")):
        assert {k: response.headers.get(k) for k in HEADERS} == HEADERS, response.url
        assert "frame-ancestors 'none'" in response.headers["content-security-policy"], response.url


def test_the_pages_policy_allows_its_own_scripts_and_its_import_map_only(client):
    policy = dict(d.strip().split(" ", 1) for d in client.get("/").headers["content-security-policy"].split(";"))
    parser = _InlineScripts()
    parser.feed((STATIC_DIR / "index.html").read_text())
    assert len(parser.scripts) == 1  # the import map
    digest = base64.b64encode(hashlib.sha256(parser.scripts[0].encode()).digest()).decode()
    assert policy["script-src"] == f"'self' 'sha256-{digest}'"
    assert policy["style-src"] == "'self'" and policy["object-src"] == "'none'" and policy["default-src"] == "'self'"
    assert 'style="' not in (STATIC_DIR / "index.html").read_text()  # no inline style the policy would refuse


def test_the_api_docs_page_keeps_working_with_its_own_policy(client):
    response = client.get("/docs")
    assert response.status_code == 200 and "swagger-ui" in response.text
    policy = response.headers["content-security-policy"]
    assert "https:" not in policy and "'sha256-" in policy and "'unsafe-inline'" not in policy.split(
        "script-src")[1].split(";")[0]  # the viewers come from this server (static/vendor), not a CDN
    for url in ("/static/vendor/swagger-ui-bundle.js", "/static/vendor/swagger-ui.css", "/static/vendor/redoc.standalone.js"):
        assert url in response.text + client.get("/redoc").text and client.get(url).status_code == 200, url
