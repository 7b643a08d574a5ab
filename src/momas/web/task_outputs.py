"""A web task's motion outputs: the timed trajectory and the ROS 2 bag a task body asks for
(`timed_trajectory`, `sample_hz`, `rosbag`), made by the sinks `momas run` uses (momas.outputs)
and downloaded once the task has ended from GET /api/tasks/ID/outputs/NAME:

- `timed-trajectory.json`: the file of `momas run --timed-trajectory`;
- `rosbag.zip`: the bag folder of `momas run --rosbag` (metadata.yaml and its .mcap file), zipped.

They are kept beside the task's other files in the task store's folder (ID.timed_trajectory.json,
ID.rosbag.zip; task_store.TASK_FILES) and deleted with them. In the result JSON, their `path` is
the download's address.
"""

from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

from momas.io_atomic import AtomicFile
from momas.outputs import OutputSink, motion_sinks

# download name -> (the result JSON's key, the file's suffix in the store, its media type)
OUTPUT_FILES = {"timed-trajectory.json": ("timed_trajectory", ".timed_trajectory.json", "application/json"),
                "rosbag.zip": ("rosbag", ".rosbag.zip", "application/zip")}
BAG_FOLDER = ".rosbag"  # the bag folder while it is written, zipped into ID.rosbag.zip at the end


def output_sinks(body, folder: Path, task_id: str) -> list[OutputSink]:
    """The sinks of the outputs `body` asks for, writing in the store's `folder`."""
    return motion_sinks(folder / f"{task_id}{OUTPUT_FILES['timed-trajectory.json'][1]}" if body.timed_trajectory
                        else None, body.sample_hz, folder / f"{task_id}{BAG_FOLDER}" if body.rosbag else None,
                        body.robot_backend)


def pack_outputs(result, folder: Path, task_id: str) -> None:
    """After the sinks committed: zip the bag folder (then removed), and point each output's `path`
    in the result JSON at its download."""
    bag = folder / f"{task_id}{BAG_FOLDER}"
    if bag.is_dir():
        archive = AtomicFile(folder / f"{task_id}{OUTPUT_FILES['rosbag.zip'][1]}", mode="wb")
        try:
            with zipfile.ZipFile(archive.file, "w", zipfile.ZIP_DEFLATED) as zipped:
                for path in sorted(bag.rglob("*")):
                    zipped.write(path, Path(bag.name) / path.relative_to(bag))  # unzipped: the bag folder
        except BaseException:
            archive.discard()
            raise
        archive.commit()
        shutil.rmtree(bag, ignore_errors=True)
    for name, (key, _, _) in OUTPUT_FILES.items():
        if key in result.outputs:
            result.outputs[key]["path"] = f"/api/tasks/{task_id}/outputs/{name}"
