"""The hooks a set of parts fills in (control/round_extension.py for the supervisor's parts,
control/proposal_part.py for the agents'): a hook is an attribute that is None on the interface and
a method (or an instance's slot) on the parts that fill it in.
"""

from __future__ import annotations

import functools


def hooks(parts: tuple, hook: str) -> tuple:
    """The parts' `hook` methods, those filled in (not None), in the parts' order."""
    return tuple(getattr(part, hook) for part in parts if hook in filled_hooks(type(part)))


@functools.cache
def filled_hooks(cls: type) -> frozenset[str]:
    """The attributes a part class fills in (not None on the class: a method, or a slot its
    instances set), computed once per class: building an agent's or a supervisor's hooks then
    costs nothing for the parts that fill none (the thesis's)."""
    return frozenset(name for name in dir(cls) if not name.startswith("__") and getattr(cls, name, None) is not None)
