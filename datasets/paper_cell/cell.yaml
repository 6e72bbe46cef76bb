# cellcal cell description (docs/format.md). Poses are parent_from_child: translation in metres (or
# translation_mm), rotation as declared by its key. Noise values are 1-sigma per axis.
format: 1
sessions: [session_0]
objects: [box]
robot:
  noise: {translation_mm: 0.1, rotation_deg: 0.01}
  poses: {length_unit: mm, rotation: quaternion_wxyz}
cameras:
  - name: global_0
    mount: world
    intrinsics: {width_px: 640, height_px: 480, fx_px: 525, fy_px: 525, cx_px: 319.5, cy_px: 239.5, distortion: [0.02, -0.06, 0, 0, 0]}
    pixel_noise_px: 1
  - name: global_1
    mount: world
    intrinsics: {width_px: 640, height_px: 480, fx_px: 525, fy_px: 525, cx_px: 319.5, cy_px: 239.5, distortion: [0.02, -0.06, 0, 0, 0]}
    pixel_noise_px: 1
  - name: arm
    mount: flange
    intrinsics: {width_px: 640, height_px: 480, fx_px: 595.4996, fy_px: 596.40136, cx_px: 310.64632, cy_px: 236.42889, distortion: [-0.419815, 0.170359, 0.002695, 0.000189, 0]}
    pixel_noise_px: 0.3
targets:
  - name: box_m0
    kind: marker
    mount: object/box
    dictionary: DICT_ARUCO_ORIGINAL
    id: 0
    side_m: 0.05
    offset: {translation_m: [-0.1, -0.07, 0.2], quaternion_wxyz: [1, 0, 0, 0]}
    offset_prior: {translation_mm: 0.5, rotation_deg: 0.3}
  - name: box_m1
    kind: marker
    mount: object/box
    dictionary: DICT_ARUCO_ORIGINAL
    id: 1
    side_m: 0.05
    offset: {translation_m: [0.1, 0.07, 0.2], quaternion_wxyz: [1, 0, 0, 0]}
    offset_prior: {translation_mm: 0.5, rotation_deg: 0.3}
  - name: box_m2
    kind: marker
    mount: object/box
    dictionary: DICT_ARUCO_ORIGINAL
    id: 2
    side_m: 0.05
    offset: {translation_m: [-0.2, 0.08, 0.1], quaternion_wxyz: [0.5, 0.5, -0.5, -0.5]}
    offset_prior: {translation_mm: 0.5, rotation_deg: 0.3}
  - name: box_m3
    kind: marker
    mount: object/box
    dictionary: DICT_ARUCO_ORIGINAL
    id: 3
    side_m: 0.05
    offset: {translation_m: [-0.2, -0.08, 0.1], quaternion_wxyz: [0.5, 0.5, -0.5, -0.5]}
    offset_prior: {translation_mm: 0.5, rotation_deg: 0.3}
  - name: box_m4
    kind: marker
    mount: object/box
    dictionary: DICT_ARUCO_ORIGINAL
    id: 4
    side_m: 0.05
    offset: {translation_m: [-0.1, -0.15, 0.1], quaternion_wxyz: [0.7071067811865476, 0.7071067811865475, -0, 0]}
    offset_prior: {translation_mm: 0.5, rotation_deg: 0.3}
  - name: box_m5
    kind: marker
    mount: object/box
    dictionary: DICT_ARUCO_ORIGINAL
    id: 5
    side_m: 0.05
    offset: {translation_m: [0.1, -0.15, 0.1], quaternion_wxyz: [0.7071067811865476, 0.7071067811865475, -0, 0]}
    offset_prior: {translation_mm: 0.5, rotation_deg: 0.3}
  - name: tool_grid
    kind: aruco_grid
    mount: flange
    dictionary: DICT_ARUCO_ORIGINAL
    first_id: 10
    markers_x: 2
    markers_y: 2
    side_m: 0.1
    separation_m: 0.02
files: {snapshots: snapshots.csv, observations: observations.csv}
