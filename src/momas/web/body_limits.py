"""The request body limits of the web app (momas.limits): size (413), JSON nesting and numbers of
more than MAX_JSON_NUMBER_DIGITS digits (422; a longer run of digits, in a string too), checked
before any route parses a body (whatever the case of its Content-Type).

`BodyLimits` is a plain ASGI middleware: it refuses a body whose Content-Length is over the limit
without reading it, reads any other body at most one chunk past the limit, and replays the body it
read to the app. The nesting scan runs in a worker thread, off the event loop.
"""

from __future__ import annotations

import asyncio
import json
import re
import sys

from momas.limits import DEFAULT_MAX_BODY_BYTES, MAX_JSON_DEPTH, json_depth_exceeds

BODY_METHODS = frozenset({"POST", "PUT", "PATCH"})
MAX_JSON_NUMBER_DIGITS = sys.get_int_max_str_digits() or 4300  # a longer run of digits is refused (422)
_LONG_NUMBER = re.compile(rb"[0-9]{%d}" % (MAX_JSON_NUMBER_DIGITS + 1))


class BodyLimits:
    """Wraps an ASGI app: request bodies of at most `max_bytes` bytes, JSON nested at most MAX_JSON_DEPTH."""

    def __init__(self, app, max_bytes: int = DEFAULT_MAX_BODY_BYTES):
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or scope["method"] not in BODY_METHODS:
            await self.app(scope, receive, send)
            return
        headers = dict(scope["headers"])
        length = headers.get(b"content-length", b"")
        if length.isdigit() and int(length) > self.max_bytes:
            await self._too_large(send)
            return
        chunks, size, more = [], 0, True
        while more:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > self.max_bytes:
                await self._too_large(send)
                return
            chunks.append(chunk)
            more = message.get("more_body", False)
        body = b"".join(chunks)
        if b"json" in headers.get(b"content-type", b"").lower():  # media types are case-insensitive
            if await asyncio.to_thread(json_depth_exceeds, body):
                await _refuse(send, f"body: JSON nested deeper than {MAX_JSON_DEPTH} levels (the limit)")
                return
            if _LONG_NUMBER.search(body):  # Python's int() refuses it: the parser would fail with a 500
                await _refuse(send, f"body: a number of more than {MAX_JSON_NUMBER_DIGITS} digits (the limit)")
                return
        replayed = False

        async def replay():
            nonlocal replayed
            if replayed:
                return await receive()  # the client's disconnect, as the app would have seen it
            replayed = True
            return {"type": "http.request", "body": body, "more_body": False}

        await self.app(scope, replay, send)

    async def _too_large(self, send) -> None:
        await _respond(send, 413, {"detail": f"body: larger than the limit of {self.max_bytes} bytes "
                                             "(momas serve --max-body-bytes)"})


async def _refuse(send, why: str) -> None:
    await _respond(send, 422, {"detail": [{"loc": ["body"], "type": "value_error", "msg": why}]})


async def _respond(send, status: int, content: dict) -> None:
    data = json.dumps(content).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(data)).encode())]})
    await send({"type": "http.response.body", "body": data})
