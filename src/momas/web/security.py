"""What keeps other web sites out of `momas serve` (docs/security.md): an ASGI middleware.

- Host check (DNS rebinding): a request whose Host header is not one of the allowed host names
  (the bind address, localhost, 127.0.0.1, [::1], and `momas serve --allowed-host NAME`) gets 421.
- Cross-site WebSockets (the page's live connection, /api/live): a handshake whose Origin is not this
  server is refused (HTTP 403), as is one with another Host: browsers let any site open a WebSocket.
- Cross-site requests (CSRF): a request that may change state (any method but GET, HEAD, OPTIONS)
  gets 403 when the browser says it comes from another site (Sec-Fetch-Site, Origin), and 415
  unless it is `Content-Type: application/json`, which no HTML form can send and no other site's
  script can send without a CORS preflight the app never grants.
- Security headers on every response: a Content-Security-Policy (a route may send its own, e.g.
  the API docs page; `PAGE_CSP` otherwise), nosniff, no framing, no referrer, same-origin resources.
"""

from __future__ import annotations

import base64
import hashlib
import json
import re
from collections.abc import Iterable
from urllib.parse import urlsplit

LOOPBACK_HOSTS = ("localhost", "127.0.0.1", "[::1]")
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
SAME_ORIGIN_FETCH_SITES = frozenset({"same-origin", "none"})  # "none": typed in the address bar, a bookmark
JSON_TYPE = "application/json"
_INLINE_SCRIPT = re.compile(r"<script(?![^>]*\bsrc=)[^>]*>(.*?)</script>", re.DOTALL | re.IGNORECASE)

SECURITY_HEADERS = (
    (b"x-content-type-options", b"nosniff"),
    (b"x-frame-options", b"DENY"),
    (b"referrer-policy", b"no-referrer"),
    (b"cross-origin-resource-policy", b"same-origin"),
    (b"cross-origin-opener-policy", b"same-origin"),
)


def content_security_policy(script_src: Iterable[str] = (), style_src: Iterable[str] = (),
                            img_src: Iterable[str] = ()) -> str:
    """A policy allowing this server's own scripts, styles, images and fetches, plus the sources given."""
    return "; ".join([
        "default-src 'self'", " ".join(["script-src 'self'", *script_src]), " ".join(["style-src 'self'", *style_src]),
        " ".join(["img-src 'self' data: blob:", *img_src]), "connect-src 'self'", "object-src 'none'",
        "base-uri 'none'", "form-action 'self'", "frame-ancestors 'none'"])


def inline_script_hashes(html: str) -> list[str]:
    """The CSP sources ('sha256-...') of the inline scripts of `html` (the page's import map)."""
    return [f"'sha256-{base64.b64encode(hashlib.sha256(body.encode()).digest()).decode()}'"
            for body in _INLINE_SCRIPT.findall(html)]


REPORT_CSP = "default-src 'none'; style-src 'unsafe-inline'; img-src data:; frame-ancestors 'none'; sandbox"
"""A sweep report (momas report): one inline style sheet, figures as data: URLs, no script at all."""


def host_name(host_header: str) -> str:
    """The host name of a Host header, lower case, without the port ("[::1]:8000" -> "[::1]")."""
    host = host_header.strip().lower()
    if host.startswith("["):
        return host[:host.find("]") + 1] if "]" in host else host
    return host.rsplit(":", 1)[0] if host.count(":") == 1 else host


def allowed_host_names(bind_host: str, extra: Iterable[str] = ()) -> frozenset[str]:
    """The Host names served: loopback's, the bind address's ([] around IPv6) and the extra names."""
    names = {*LOOPBACK_HOSTS}
    for name in (bind_host, *extra):
        name = name.strip().lower()
        names.add(f"[{name}]" if ":" in name and not name.startswith("[") else name)
    return frozenset(names)


class SecurityMiddleware:
    """The checks and headers of this module, around the whole app (pure ASGI: streams pass through)."""

    def __init__(self, app, allowed_hosts: frozenset[str], csp: str):
        self.app = app
        self.allowed_hosts = allowed_hosts
        self.csp = csp.encode()

    async def __call__(self, scope, receive, send):
        if scope["type"] not in ("http", "websocket"):
            return await self.app(scope, receive, send)
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        if scope["type"] == "websocket":
            if self.refusal("GET", headers) is not None or self.cross_origin(headers) is not None:
                await receive()  # websocket.connect
                await send({"type": "websocket.close", "code": 1008})  # the handshake gets 403
                return
            return await self.app(scope, receive, send)
        refusal = self.refusal(scope["method"], headers)
        if refusal is not None:
            status, message = refusal
            body = json.dumps({"detail": message}).encode()
            await send({"type": "http.response.start", "status": status, "headers": [
                (b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                *self._headers([])]})
            await send({"type": "http.response.body", "body": body})
            return

        async def send_with_headers(message):
            if message["type"] == "http.response.start":
                message = {**message, "headers": self._headers(list(message.get("headers", [])))}
            await send(message)

        await self.app(scope, receive, send_with_headers)

    def refusal(self, method: str, headers: dict[str, str]) -> tuple[int, str] | None:
        """(status, message) for a request refused, None for one let through."""
        host = host_name(headers.get("host", ""))
        if host not in self.allowed_hosts:
            return 421, (f"host: {host or 'none'} is not a name of this server "
                         "(momas serve --allowed-host NAME adds one)")
        if method in SAFE_METHODS:
            return None
        site = headers.get("sec-fetch-site")
        if site is not None and site not in SAME_ORIGIN_FETCH_SITES:
            return 403, f"origin: a {site} request cannot change anything here"
        refusal = self.cross_origin(headers)
        if refusal is not None:
            return refusal
        content_type = headers.get("content-type", "").split(";")[0].strip().lower()
        if content_type != JSON_TYPE:
            return 415, f"content-type: must be {JSON_TYPE}, got {content_type or 'none'}"
        return None

    @staticmethod
    def cross_origin(headers: dict[str, str]) -> tuple[int, str] | None:
        """403 when the Origin header names another server than the Host header."""
        origin = headers.get("origin")
        if origin is not None and urlsplit(origin).netloc.lower() != headers.get("host", "").strip().lower():
            return 403, f"origin: {origin} is not this server"
        return None

    def _headers(self, headers: list[tuple[bytes, bytes]]) -> list[tuple[bytes, bytes]]:
        present = {name.lower() for name, _ in headers}
        added = [(b"content-security-policy", self.csp), *SECURITY_HEADERS]
        return headers + [(name, value) for name, value in added if name not in present]


DOCS_VENDOR = "/static/vendor"  # Swagger UI and ReDoc, from npm (make vendor) like three.js: no CDN


def docs_page_csp(html: str) -> str:
    """The policy of an API docs page (/docs, /redoc): this server's own files, the page's inline
    script (its hash), inline styles (both viewers set styles inline) and ReDoc's search worker (blob:)."""
    return content_security_policy(script_src=inline_script_hashes(html), style_src=["'unsafe-inline'"]) + \
        "; worker-src blob:"


DOCS_STYLE = "/static/docs.css"  # the app's corrections of the viewers' colours (contrast), docs/web.md
DOCS_LABELS = "/static/docs-labels.js"  # names for Swagger UI's "Try it out" fields (it gives them none)

# ReDoc's theme (https://redocly.com/docs/redoc/config): colours with a contrast of at least 4.5:1
# (WCAG AA) where ReDoc's defaults have less (grey headers, red code, the error tabs).
REDOC_OPTIONS = {"theme": {"colors": {"responses": {"error": {"tabTextColor": "#ff8a80"}}},
                           "typography": {"code": {"color": "#b71c1c"}}}}

_REDOC_PAGE = """<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<link rel="icon" href="data:,">
<style>body {{ margin: 0; padding: 0; }}</style>
<link rel="stylesheet" href="{css}">
</head>
<body>
<main id="redoc"></main>
<script src="{js}"></script>
<script>Redoc.init({spec}, {options}, document.getElementById('redoc'));</script>
</body>
</html>
"""


def add_docs_pages(app) -> None:
    """/docs (Swagger UI) and /redoc (ReDoc), the viewers served by this server (they work offline),
    each with its policy; the app's stylesheet (DOCS_STYLE) and options make them accessible
    (tests/test_web_a11y.py: no serious or critical axe-core violation)."""
    from fastapi.openapi.docs import get_swagger_ui_html
    from fastapi.responses import HTMLResponse

    def with_policy(html: str) -> HTMLResponse:
        return HTMLResponse(html, headers={"content-security-policy": docs_page_csp(html)})

    @app.get("/docs", include_in_schema=False)
    async def swagger_ui():
        page = get_swagger_ui_html(
            openapi_url=app.openapi_url, title=f"{app.title} - API docs", swagger_favicon_url="data:,",
            swagger_js_url=f"{DOCS_VENDOR}/swagger-ui-bundle.js", swagger_css_url=f"{DOCS_VENDOR}/swagger-ui.css",
            # no deep links: Swagger UI puts each operation's link inside its button (nested interactive);
            # no syntax colours: several of its highlighter's colours have too little contrast
            swagger_ui_parameters={"deepLinking": False, "syntaxHighlight": False})
        html = page.body.decode().replace("<html>", '<html lang="en">', 1)  # FastAPI's page names no language
        html = html.replace("</head>", f'<link rel="stylesheet" href="{DOCS_STYLE}">\n</head>', 1)
        return with_policy(html.replace("</body>", f'<script src="{DOCS_LABELS}" defer></script>\n</body>', 1))

    @app.get("/redoc", include_in_schema=False)
    async def redoc():
        return with_policy(_REDOC_PAGE.format(title=f"{app.title} - ReDoc", js=f"{DOCS_VENDOR}/redoc.standalone.js",
                                              spec=json.dumps(app.openapi_url), options=json.dumps(REDOC_OPTIONS),
                                              css=DOCS_STYLE))
