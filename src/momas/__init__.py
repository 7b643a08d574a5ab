"""momas: a multi-agent Contract-Net controller for mobile manipulators.

Layers (dependencies point downwards only): CONTRIBUTING.md, checked by `lint-imports` (pyproject.toml).
"""

__version__ = "0.1.0"
