"""Reading the text files a user names (scenario files, robot files, sniff files): one function,
so that every check on what is read (its size, its encoding) applies to all of them; and one YAML
loader for the YAML among them (`load_yaml`: no aliases, no duplicate keys, bounded nesting)."""

from __future__ import annotations

from pathlib import Path

import yaml

from momas.errors import InvalidInput
from momas.limits import MAX_INTEGER_DIGITS, MAX_YAML_DEPTH, file_too_large, max_file_bytes


def read_text_file(path: str | Path, field: str, error: type[InvalidInput] = InvalidInput,
                   limit_bytes: int | None = None) -> str:
    """The UTF-8 text of the file at `path`, reading at most `limit_bytes` + 1 bytes whatever the
    file is (a device, a pipe, a growing file); `limit_bytes` defaults to momas.limits.max_file_bytes().
    A file that cannot be read, is over the limit or is not UTF-8 text is `error(field, "PATH: why")`,
    one line (the byte offset of the first bad byte, from 0)."""
    limit = max_file_bytes() if limit_bytes is None else limit_bytes
    try:
        with open(path, "rb") as stream:
            data = stream.read(limit + 1)
    except OSError as exc:
        raise error(field, f"cannot read {path}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise file_too_large(field, path, limit, error) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(field, f"{path}: not UTF-8 text (byte {exc.start} is {data[exc.start]:#04x})") from None


class _UserYamlLoader(yaml.SafeLoader):
    """PyYAML's safe loader, with what a small hostile file could do refused as it is composed:
    anchors and aliases (nine aliases of nine, nine deep, are 9**9 nodes: the "billion laughs"),
    nesting deeper than MAX_YAML_DEPTH (the composer recurses), duplicate keys (the last one would
    win, silently) and integers of more than MAX_INTEGER_DIGITS digits (int() refuses 4,300)."""

    def __init__(self, text: str):
        super().__init__(text)
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            raise _refused(self.peek_event(), _NO_ALIASES)
        event = self.peek_event()
        if getattr(event, "anchor", None) is not None:
            raise _refused(event, _NO_ALIASES)
        if isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
            self._depth += 1
            if self._depth > MAX_YAML_DEPTH:
                raise _refused(event, f"nested deeper than {MAX_YAML_DEPTH} levels (the limit)")
        node = super().compose_node(parent, index)
        if isinstance(node, (yaml.SequenceNode, yaml.MappingNode)):
            self._depth -= 1
        return node

    def construct_mapping(self, node, deep=False):
        seen: set = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":  # "<<": PyYAML merges it below
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:  # an unhashable key: PyYAML's own error follows
                break
            if duplicate:
                raise _refused(key_node, f"duplicate key {key!r}")
            seen.add(key)
        return super().construct_mapping(node, deep)

    def construct_yaml_int(self, node):
        digits = sum(c.isalnum() for c in str(node.value))
        if digits > MAX_INTEGER_DIGITS:
            raise _refused(node, f"an integer of {digits} digits: at most {MAX_INTEGER_DIGITS} are accepted")
        return super().construct_yaml_int(node)


_UserYamlLoader.add_constructor("tag:yaml.org,2002:int", _UserYamlLoader.construct_yaml_int)


_NO_ALIASES = "anchors (&name) and aliases (*name) are not accepted in momas files: write each value out"


class _Refused(yaml.YAMLError):
    pass


def _refused(mark_holder, why: str) -> _Refused:
    mark = mark_holder.start_mark
    return _Refused(f"line {mark.line + 1}: {why}")


def load_yaml(text: str, source: str, error: type[InvalidInput] = InvalidInput, given_by: str | None = None):
    """The data of the YAML document `text` (a user's file, named `source` in errors), read by
    _UserYamlLoader; anything it refuses, or any YAML error, is `error` about the whole file `source`
    (named by the field `given_by`, if any): "given_by: source: line N: why", one line."""
    loader = _UserYamlLoader(text)
    try:
        return loader.get_single_data()
    except _Refused as exc:
        raise error(None, str(exc)).in_file(source, given_by) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}: " if mark is not None else ""
        raise error(None, f"not valid YAML: {where}{exc.problem or exc.context}").in_file(source, given_by) from None
    except yaml.YAMLError as exc:
        raise error(None, f"not valid YAML ({exc.__class__.__name__})").in_file(source, given_by) from None
    finally:
        loader.dispose()
