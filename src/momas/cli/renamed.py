"""Options with deprecated spellings: `--max-rounds` still works for `--max-rounds`, with one
warning line on stderr naming the new option (the words: docs/cli.md, Vocabulary)."""

from __future__ import annotations

import argparse
import sys


class RenamedOption(argparse.Action):
    """An option whose first spelling is current and the others deprecated: stores its value (or True,
    with `flag`) and warns once on stderr when a deprecated spelling is used."""

    def __init__(self, option_strings, dest, flag: bool = False, **kwargs):
        if flag:
            kwargs.update(nargs=0)
        self.flag = flag
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        if option_string is not None and option_string != self.option_strings[0]:
            print(f"momas: warning: {option_string} is deprecated: use {self.option_strings[0]} "
                  "(docs/cli.md, Vocabulary)", file=sys.stderr)
        setattr(namespace, self.dest, True if self.flag else values)


def add_renamed_option(parser, option: str, old: list[str] | tuple[str, ...], **kwargs) -> None:
    """Add `option` with its deprecated spellings `old` (none: a plain option) to `parser`."""
    if not old:
        parser.add_argument(option, **kwargs)
        return
    if kwargs.pop("action", None) == "store_true":
        kwargs.update(flag=True, default=kwargs.get("default", False))
    parser.add_argument(option, *old, action=RenamedOption, **kwargs)
