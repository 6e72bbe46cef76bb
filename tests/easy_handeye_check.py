#!/usr/bin/python3
"""Checks easy_handeye calibration files as their readers take them, so that the tests see what they would
refuse. ROS 1 easy_handeye (NAMESPACE.yaml): HandeyeCalibration.from_dict passes `parameters` as keyword
arguments to HandeyeCalibrationParameters (so only its eight names, `namespace` required) and reads
`transformation` x, y, z, qx, qy, qz, qw; the file is found by the last part of the namespace.
easy_handeye2 (NAME.calib): set_message_fields fills a HandeyeCalibration message (parameters: name,
calibration_type, four frame names, freehand_robot_movement, move_group_namespace, move_group; transform:
translation x, y, z and rotation x, y, z, w), refusing an unknown field, an int for a float64 and a non-string
for a string; the file is found by `name`. Both read with PyYAML (YAML 1.1). Usage: easy_handeye_check.py
FILE...; exit 0 and "ok N files", or exit 1 with the first problem."""
import math
import os
import sys

import yaml

ROS1_PARAMETERS = {"namespace", "move_group_namespace", "move_group", "eye_on_hand", "robot_base_frame",
                   "robot_effector_frame", "tracking_base_frame", "tracking_marker_frame"}
ROS2_STRINGS = {"name", "calibration_type", "robot_base_frame", "robot_effector_frame", "tracking_base_frame",
                "tracking_marker_frame", "move_group_namespace", "move_group"}


def fail(path, message):
    print(f"{path}: {message}")
    sys.exit(1)


def floats(path, where, d, keys):
    if not isinstance(d, dict) or set(d) != set(keys):
        fail(path, f"{where}: expected exactly {sorted(keys)}")
    for k in keys:
        if not isinstance(d[k], float):
            fail(path, f"{where}.{k}: {d[k]!r} is not a float")
    return [d[k] for k in keys]


def unit(path, q):
    if abs(math.sqrt(sum(v * v for v in q)) - 1.0) > 1e-9:
        fail(path, "the rotation is not a unit quaternion")


def check_ros1(path, doc):
    p = doc.get("parameters")
    if not isinstance(p, dict) or not set(p) <= ROS1_PARAMETERS or "namespace" not in p:
        fail(path, f"parameters: expected keyword arguments among {sorted(ROS1_PARAMETERS)} with namespace")
    if not isinstance(p.get("eye_on_hand"), bool):
        fail(path, "parameters.eye_on_hand: not a boolean")
    frame = "robot_effector_frame" if p["eye_on_hand"] else "robot_base_frame"
    for k in (frame, "tracking_base_frame"):
        if not isinstance(p.get(k), str) or not p[k]:
            fail(path, f"parameters.{k}: a frame name is needed")
    if os.path.basename(path) != p["namespace"].rstrip("/").split("/")[-1] + ".yaml":
        fail(path, "the file name is not the namespace's last part + .yaml, where publish.launch looks")
    unit(path, floats(path, "transformation", doc.get("transformation"), ["x", "y", "z", "qx", "qy", "qz", "qw"])[3:])


def check_ros2(path, doc):
    if not isinstance(doc, dict) or not set(doc) <= {"parameters", "transform"}:
        fail(path, "expected the fields parameters and transform")
    p = doc.get("parameters")
    if not isinstance(p, dict) or not set(p) <= ROS2_STRINGS | {"freehand_robot_movement"}:
        fail(path, "parameters: a field HandeyeCalibrationParameters does not have")
    for k, v in p.items():
        if (k == "freehand_robot_movement") != isinstance(v, bool) or (k in ROS2_STRINGS and not isinstance(v, str)):
            fail(path, f"parameters.{k}: {v!r} has the wrong type")
    if p.get("calibration_type") not in ("eye_in_hand", "eye_on_base"):
        fail(path, "parameters.calibration_type: expected eye_in_hand or eye_on_base")
    if os.path.basename(path) != p.get("name", "") + ".calib":
        fail(path, "the file name is not parameters.name + .calib, where publish.launch.py looks")
    t = doc.get("transform")
    if not isinstance(t, dict) or set(t) != {"translation", "rotation"}:
        fail(path, "transform: expected translation and rotation")
    floats(path, "transform.translation", t["translation"], ["x", "y", "z"])
    unit(path, floats(path, "transform.rotation", t["rotation"], ["x", "y", "z", "w"]))


def main(paths):
    for path in paths:
        with open(path) as f:
            doc = yaml.safe_load(f)
        if not isinstance(doc, dict):
            fail(path, "not a YAML mapping")
        (check_ros2 if path.endswith(".calib") else check_ros1)(path, doc)
    print(f"ok {len(paths)} files")


if __name__ == "__main__":
    main(sys.argv[1:])
