"""Robot descriptions: the built-in file and clear errors on malformed files."""

import math
from importlib import resources

import numpy as np
import pytest
import yaml

from momas.errors import RobotFileError
from momas.robot.catalog import load_robot
from momas.robot.workspace import vertical_reach_mm


def test_builtin_robot():
    model = load_robot("robuter_ulm")
    assert model.n_joints == 6 and len(model.source.rows) == 7
    assert len(model.frames) == 7  # the fixed elbow frame merged, plus the tool frame
    assert model.mount_mm == (30.0, 0.0, 640.0)
    assert [round(math.degrees(j.max_rad)) for j in model.joints] == [96, 88, 160, 107, 40, 91]
    assert [round(math.degrees(j.min_rad)) for j in model.joints] == [-95, -24, -2, -50, -73, -91]
    assert model.source.rows[2].joint is None and model.source.rows[2].a_mm == 402.0
    with pytest.raises(Exception):
        model.name = "other"  # immutable


def write(tmp_path, data):
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def base_data():
    return yaml.safe_load(resources.files("momas.robots").joinpath("robuter_ulm.yaml").read_text())


def test_user_file_in_metres_and_radians(tmp_path):
    data = base_data()
    data["units"] = {"length": "m", "angle": "rad"}
    for row in data["chain"]:
        for key in ("a", "d"):
            row[key] = row[key] / 1000.0
        row["alpha"] = math.radians(row["alpha"])
        if "limits" in row:
            row["limits"] = [math.radians(v) for v in row["limits"]]
    model = load_robot(write(tmp_path, data))
    reference = load_robot()
    for ours, theirs in zip(model.source.rows, reference.source.rows):
        assert ours.a_mm == pytest.approx(theirs.a_mm) and ours.d_mm == pytest.approx(theirs.d_mm)
        assert ours.alpha_rad == pytest.approx(theirs.alpha_rad)
    for ours, theirs in zip(model.frames, reference.frames):
        np.testing.assert_allclose(ours.matrix(), theirs.matrix(), atol=1e-9)


@pytest.mark.parametrize("mutate, key", [
    (lambda d: d["chain"][0].pop("d"), "chain[0].d"),
    (lambda d: d["chain"][1].update(limits=[10, -10]), "chain[1].limits"),
    (lambda d: d["chain"][1].pop("limits"), "chain[1].limits"),
    (lambda d: d["units"].update(length="inch"), "units.length"),
    (lambda d: d.pop("mount_mm"), "mount_mm"),
    (lambda d: d.pop("chain"), "chain"),
    (lambda d: d["chain"][3].update(a="long"), "chain[3].a"),
    (lambda d: d["base"].update(type="omni"), "base.type"),
])
def test_malformed_files_name_the_key(tmp_path, mutate, key):
    data = base_data()
    mutate(data)
    with pytest.raises(RobotFileError, match=key.replace("[", r"\[").replace("]", r"\]")):
        load_robot(write(tmp_path, data))


def test_unknown_robot():
    with pytest.raises(RobotFileError, match="robot"):
        load_robot("no_such_robot")


def test_vertical_reach_bounds_every_sampled_height():
    import numpy as np

    from momas.robot.kinematics import effector_poses

    model = load_robot()
    low, high = vertical_reach_mm(model)
    rng = np.random.default_rng(0)
    lo, hi = np.array([(j.min_rad, j.max_rad) for j in model.joints]).T
    heights = effector_poses(model, np.zeros((20000, 3)), rng.uniform(lo, hi, (20000, 6)))[:, 2, 3]
    assert low <= heights.min() and heights.max() <= high
    assert heights.min() - low < 60 and high - heights.max() < 60  # and the band is tight


def test_equal_models_hash_alike_and_models_that_share_a_name_stay_apart_as_keys():
    """RobotModel.__hash__ takes the name and the number of joints only (a cheap key per target);
    == still compares everything."""
    import dataclasses

    model = load_robot("robuter_ulm")
    again = dataclasses.replace(model)  # an equal copy
    assert model is not again and model == again and hash(model) == hash(again)
    moved = dataclasses.replace(model, mount_mm=(0.0, 0.0, 1.0))  # same name, same joints, another robot
    assert moved != model and hash(moved) == hash(model)
    table = {model: "robuter", moved: "moved"}
    assert table[again] == "robuter" and table[dataclasses.replace(model, mount_mm=(0.0, 0.0, 1.0))] == "moved"
