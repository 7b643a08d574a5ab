"""How agents are executed: `direct` (in-process, deterministic)."""

RUNTIMES = ("direct",)
