image_width: 640
image_height: 480
camera_name: arm
camera_matrix: {rows: 3, cols: 3, data: [595.4996, 0, 310.64632, 0, 596.40136, 236.42889, 0, 0, 1]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [-0.419815, 0.170359, 0.002695, 0.000189, 0]}
rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
projection_matrix: {rows: 3, cols: 4, data: [595.4996, 0, 310.64632, 0, 0, 596.40136, 236.42889, 0, 0, 0, 1, 0]}
