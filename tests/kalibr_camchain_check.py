#!/usr/bin/python3
"""Checks a camchain file as Kalibr's reader (kalibr_common/ConfigReader.py) checks it, so that the tests see
what Kalibr would refuse: the file read with PyYAML's safe_load (YAML 1.1: 525 is an int, 1e-05 a string),
per camera a pinhole or omni model whose focal lengths and principal point are non-negative floats, a radtan,
equidistant or none distortion model with 4 coefficients, a resolution of 2 ints, a string rostopic, and from
cam1 on a 4x4 T_cn_cnm1 that is a rigid transformation. Usage: kalibr_camchain_check.py FILE; exit 0 and
"ok N cameras", or exit 1 with the first problem."""
import math
import sys

import yaml


def fail(camera, message):
    print(f"{camera}: {message}")
    sys.exit(1)


def check_camera(name, cam, index):
    model, intrinsics = cam.get("camera_model"), cam.get("intrinsics")
    if model not in ("pinhole", "omni"):
        fail(name, f"unknown camera model {model!r}")
    expected = 4 if model == "pinhole" else 5
    if not isinstance(intrinsics, list) or len(intrinsics) != expected:
        fail(name, f"invalid intrinsics for {model}: expected {expected} numbers")
    focal, centre = intrinsics[-4:-2], intrinsics[-2:]
    if not all(isinstance(v, float) and v >= 0.0 for v in focal):
        fail(name, "invalid focalLength (2 floats)")
    if not all(isinstance(v, float) and v >= 0.0 for v in centre):
        fail(name, "invalid principalPoint")
    if cam.get("distortion_model") not in ("radtan", "equidistant", "none"):
        fail(name, f"unknown distortion model {cam.get('distortion_model')!r}")
    coeffs = cam.get("distortion_coeffs")
    if not isinstance(coeffs, list) or len(coeffs) != 4:
        fail(name, "distortion model requires 4 coefficients")
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in coeffs):
        fail(name, "distortion coefficients must be numbers")
    resolution = cam.get("resolution")
    if not isinstance(resolution, list) or len(resolution) != 2 or not all(isinstance(v, int) for v in resolution):
        fail(name, "invalid resolution")
    if not isinstance(cam.get("rostopic"), str):
        fail(name, "rostopic has to be a string")
    if index == 0:
        return
    t = cam.get("T_cn_cnm1")
    if not isinstance(t, list) or len(t) != 4 or not all(isinstance(r, list) and len(r) == 4 for r in t):
        fail(name, "invalid camera baseline (T_cn_cnm1 must be 4x4)")
    if not all(isinstance(v, (int, float)) for r in t for v in r):
        fail(name, "invalid camera baseline (non-numeric entry)")
    if any(abs(t[3][c] - (1.0 if c == 3 else 0.0)) > 1e-12 for c in range(4)):
        fail(name, "invalid camera baseline (last row must be 0 0 0 1)")
    for a in range(3):
        for b in range(3):
            dot = sum(t[k][a] * t[k][b] for k in range(3))
            if abs(dot - (1.0 if a == b else 0.0)) > 1e-9:
                fail(name, "invalid camera baseline (rotation not orthonormal)")


def main():
    with open(sys.argv[1]) as f:
        chain = yaml.safe_load(f)
    if not isinstance(chain, dict) or "cam0" not in chain:
        fail("file", "no cam0")
    n = 0
    while f"cam{n}" in chain:
        check_camera(f"cam{n}", chain[f"cam{n}"], n)
        n += 1
    if len([k for k in chain if k.startswith("cam")]) != n:
        fail("file", "camera numbers are not consecutive from cam0")
    print(f"ok {n} cameras")


if __name__ == "__main__":
    main()
