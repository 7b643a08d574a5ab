# The documentation site: `make docs` builds it with --strict into site/ (gitignored).
site_name: momas
site_description: A multi-agent Contract-Net controller for mobile manipulators, rebuilt from a 2014 JADE thesis
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  font: false  # no Google Fonts: the site loads nothing from outside (as the web app)
  palette:
    - scheme: default
      primary: indigo

# Every link to a page or to a heading of a page must resolve (--strict turns these into errors).
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            docstring_style: google
            show_signature_annotations: true
            separate_signature: true
  # Renders docs/notebooks/*.ipynb as pages (stored outputs; never executed at build time).
  - mkdocs-jupyter:
      include: ["notebooks/*.ipynb"]
      execute: false

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Installing: install.md
  - The Python API: python-api.md
  - Notebooks:
      - Quick start: notebooks/quickstart.ipynb
      - Agents in a notebook: notebooks/agents.ipynb
  - Using momas:
      - The command line and its JSON: cli.md
      - The task schema: schema.md
      - The trace file and the message log: trace.md
      - Reproducing the thesis: thesis.md
      - Robots: robots.md
      - Runtimes and distributed agents: runtimes.md
      - Deploying on several hosts: deploy.md
      - The web app and its API: web.md
      - Performance: performance.md
  - Robustness:
      - Limits: limits.md
      - Degraded and failed runs: failures.md
      - Interrupts and files: interrupts.md
      - Security: security.md
  - Beyond the thesis:
      - Overview: features/index.md
      - Adaptive footsteps: features/adaptive-steps.md
      - Faults during a run: features/faults.md
      - Scenario files: features/scenario-files.md
      - Orientation targets: features/orientation.md
      - Moving targets: features/moving-targets.md
      - Obstacles: features/obstacles.md
      - Timed trajectories: features/timed-trajectories.md
      - ROS 2 bags: features/ros2.md
      - Link geometry and 3-D obstacles: features/geometry.md
  - Design:
      - Architecture: architecture.md
      - How to add a feature: extending.md
      - The system specification: spec.md
  - API reference:
      - momas.api: reference/api.md
      - momas.schema: reference/schema.md
      - momas.result: reference/result.md
      - momas.robot: reference/robot.md
      - momas.control: reference/control.md
      - momas.acl: reference/acl.md
