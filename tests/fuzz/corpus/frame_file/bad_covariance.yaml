format: 1
kind: result
frames:
  - {name: "camera/cam_1", kind: camera, parent: "world", pose: {translation_m: [1, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}, covariance: [[1, 0], [0, 1]]}
