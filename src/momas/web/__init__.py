"""The web app (`momas serve`): scenarios, live 3-D robot, plots, agents panel, sniffer, faults, sweeps.

Layers: `schemas` (the API's JSON bodies), `recorder` (what the agents panel and the sniffer show,
derived from the ACL messages), `scene` (joint-frame positions for the 3-D view), `tasks` (tasks
in worker threads, the concurrency limit), `figures` (PNG plots of a task), `sweeps` (`momas sweep`
and `momas report` as subprocesses), `app` (the FastAPI routes). The browser code is in static/.
"""
