"""The sweep page's API: `momas sweep --out DIR` then `momas report DIR`, run by the app as subprocesses;
the sweep's figures as PNG and as SVG (issue 22, point 13).

Needs the `momas sweep` and `momas report` commands (built in another branch): it passes once they
are merged.
"""

from __future__ import annotations

import time
import xml.etree.ElementTree as ET

import pytest

from web_helpers import web_app, web_client

pytestmark = pytest.mark.slow  # a sweep and its whole report: tens of seconds
# A small sweep (the report's parts do not need the default 405 runs; the full one: momas bench --sweep).
SMALL = {"scenarios": [1, 2], "steps_set": [5, 10]}

SWEEP_TIMEOUT_S = 900
SVG = "{http://www.w3.org/2000/svg}svg"


def test_sweep_runs_reports_and_serves_its_figures(tmp_path):
    data = tmp_path / "data"
    with web_client(web_app(data)) as client:
        response = client.post("/api/sweeps", json=SMALL)
        assert response.status_code == 201
        sweep_id = response.json()["id"]
        assert client.post("/api/sweeps", json=SMALL).status_code == 429  # one sweep at a time
        deadline = time.monotonic() + SWEEP_TIMEOUT_S
        seen_done, stages = set(), []
        while True:
            status = client.get(f"/api/sweeps/{sweep_id}").json()
            seen_done.add(status["done"])
            if status["state"] == "reporting" and status["report_progress"]["stage"] not in stages:
                stages.append(status["report_progress"]["stage"])
            if status["state"] in ("done", "failed") or time.monotonic() > deadline:
                break
            time.sleep(0.5)
        assert status["state"] == "done", status
        assert status["total"] > 0 and status["done"] == status["total"]
        assert (data / "sweeps" / sweep_id / "results.csv").is_file()
        assert status["figures"] and status["report"]
        # Progress through the report: its parts in order (the page shows "report k / n: stage"). Which
        # parts a poll every 0.5 s sees depends on the machine's pace (a fast one may pass a part between
        # two polls): only their order is checked, not how many were seen.
        steps = status["report_progress"]["steps"]
        assert status["report_progress"] == {"stage": "done", "step": steps, "steps": steps} and steps == 7
        order = ["footstep study", "retained steps", "modes side by side", "classical comparison", "step policies",
                 "tracking", "page"]
        assert [s for s in order if s in stages] == [s for s in stages if s not in (None, "done")]
        assert status["options"] == SMALL and client.get("/api/sweeps").json()[0]["id"] == sweep_id
        for name in status["figures"]:
            png = client.get(f"/api/sweeps/{sweep_id}/figures/{name}")
            assert png.status_code == 200 and png.content[:8] == b"\x89PNG\r\n\x1a\n"
            svg = client.get(f"/api/sweeps/{sweep_id}/figures/{name.removesuffix('.png')}.svg")
            assert svg.status_code == 200 and svg.headers["content-type"] == "image/svg+xml"
            assert ET.fromstring(svg.content).tag == SVG
        assert all(name.endswith(".png") for name in status["figures"])
        assert client.get(f"/api/sweeps/{sweep_id}/figures/nothing.svg").status_code == 404
        report = client.get(f"/api/sweeps/{sweep_id}/report.html")
        assert report.status_code == 200 and "<html" in report.text.lower()
        assert client.get(f"/api/sweeps/{sweep_id}/figures/results.csv").status_code == 404
