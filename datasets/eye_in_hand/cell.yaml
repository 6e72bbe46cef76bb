# cellcal cell description (docs/format.md). Poses are parent_from_child: translation in metres (or
# translation_mm), rotation as declared by its key. Noise values are 1-sigma per axis.
format: 1
sessions: [session_0]
robot:
  noise: {translation_mm: 0.1, rotation_deg: 0.01}
  poses: {length_unit: m, rotation: rotation_vector_rad}
cameras:
  - name: arm
    mount: flange
    intrinsics: {width_px: 640, height_px: 480, fx_px: 595.4996, fy_px: 596.40136, cx_px: 310.64632, cy_px: 236.42889, distortion: [-0.419815, 0.170359, 0.002695, 0.000189, 0]}
    pixel_noise_px: 0.3
targets:
  - name: chessboard
    kind: chessboard
    mount: world
    cols: 9
    rows: 6
    square_m: 0.03
files: {snapshots: snapshots.csv, observations: observations.csv}
