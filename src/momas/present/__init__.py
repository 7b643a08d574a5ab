"""Presentation: what a person reads or looks at of a task's result, shared by the CLI, the web app
and the report (text summaries: summary.py; per-run figures: run_figures.py)."""
