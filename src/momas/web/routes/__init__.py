"""The routes of the web app, one module per resource, each an APIRouter that `web/app.py`
includes in this order (the order of the OpenAPI document's paths): pages (the page itself),
catalog (robots, scenarios, schemas, examples), tasks (start, list, delete, controls, stop,
faults, the live connection), task_views (agents panel, sniffer, 3-D view), downloads (a finished
task's files), sweeps. What they share (the task and sweep managers, the live connections) comes
from `state.AppState`, a FastAPI dependency."""
