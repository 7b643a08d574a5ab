"""The obstacle kinds (control/obstacle_kinds): each kind parsed once into a frozen dataclass, back to
the same JSON, described by the task schema (help text and JSON Schema items) and refused in one line."""

from __future__ import annotations

import copy
import dataclasses

import pytest
from jsonschema import Draft202012Validator

from momas.control.obstacle_kinds import KINDS, parse_obstacles
from momas.errors import InvalidInput
from momas.schema import task_json_schema
from factories import make_task

ITEMS = Draft202012Validator(task_json_schema()["properties"]["obstacles"]["items"])


@pytest.mark.parametrize("name", KINDS)
def test_each_kind_parses_to_a_frozen_dataclass_and_back_to_its_json(name):
    kind = KINDS[name]
    (obstacle,) = parse_obstacles([{name: kind.EXAMPLE}])
    assert type(obstacle) is kind and obstacle.DIMENSION in (2, 3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(obstacle, dataclasses.fields(obstacle)[0].name, None)
    document = obstacle.document()
    assert list(document[name]) == [key for key in kind.PROPERTIES if key in document[name]]
    assert document == {name: {key: _floats(value) for key, value in {**document[name], **kind.EXAMPLE}.items()}}
    assert parse_obstacles([document]) == (obstacle,)
    assert hasattr(obstacle, "floor_shape" if obstacle.DIMENSION == 2 else "solid")


def _floats(value):
    return [_floats(v) for v in value] if isinstance(value, list) else float(value)


@pytest.mark.parametrize("name", KINDS)
def test_the_json_schema_and_the_parser_agree_on_each_kind(name):
    """The example is valid for both; without a required key, with an unknown key or with a value out
    of range it is refused by both, the parser's message naming the key."""
    kind = KINDS[name]
    good = {name: kind.EXAMPLE}
    assert ITEMS.is_valid(good)
    bad = [({name: {**kind.EXAMPLE, "colour": 1}}, "colour")]
    bad += [({name: {k: v for k, v in kind.EXAMPLE.items() if k != key}}, key) for key in kind.REQUIRED]
    for key, value in kind.EXAMPLE.items():
        far = copy.deepcopy(value)
        if isinstance(far, list):
            far[-1] = [1e9, 1e9] if isinstance(far[-1], list) else 1e9
        else:
            far = 1e9
        bad.append(({name: {**kind.EXAMPLE, key: far}}, key))
    for item, key in bad:
        assert not ITEMS.is_valid(item), item
        with pytest.raises(InvalidInput, match=rf"^obstacles\[0\]\.{name}(\.{key})?: "):
            parse_obstacles([item])


def test_the_schema_help_names_every_kind_and_its_keys():
    help_text = task_json_schema()["properties"]["obstacles"]["description"]
    for kind in KINDS.values():
        assert f"{kind.NOUN} {{{', '.join(kind.PROPERTIES)}}}" in help_text


@pytest.mark.parametrize("item, message", [
    ("pillar", "obstacles[0]: must be {circle: {centre_mm, radius_mm}}, {polygon: {points_mm}}, "
               "{box: {centre_mm, size_mm, yaw_deg}}, {cylinder: {centre_mm, radius_mm, height_mm}}, "
               "{sphere: {centre_mm, radius_mm}} or {capsule: {a_mm, b_mm, radius_mm}}"),
    ({"circle": 3}, "obstacles[0].circle: must be a mapping"),
    ({"box": {"centre_mm": [1, 2, 3], "size_mm": [1, 2, 3], "yaw_deg": 400}},
     "obstacles[0].box.yaw_deg: must be a number in -360..360 deg, got 400"),
])
def test_a_bad_item_gets_one_line_naming_it(item, message):
    with pytest.raises(InvalidInput) as caught:
        parse_obstacles([item])
    assert str(caught.value) == message


def test_a_task_holds_its_obstacles_typed_in_order_and_split_by_dimension():
    items = [{name: kind.EXAMPLE} for name, kind in KINDS.items() if name not in ("circle", "polygon")]
    far = [{"circle": {"centre_mm": [-5000, 0], "radius_mm": 300}},
           {"polygon": {"points_mm": [[-5000, 2000], [-4000, 2000], [-4000, 3000]]}}]
    task = make_task(target_mm=(600, 0, 900), obstacles=(items[0], far[0], *items[1:], far[1]),
                     joints_q=(0, 30, 30, 0, 0, 0))
    assert [o.KIND for o in task.obstacles] == ["box", "circle", "cylinder", "sphere", "capsule", "polygon"]
    assert [o.KIND for o in task.floor_obstacles] == ["circle", "polygon"]
    assert [o.KIND for o in task.solids] == ["box", "cylinder", "sphere", "capsule"]
