// Camera intrinsics from the files users have: OpenCV FileStorage (YAML or XML; camera_matrix,
// distortion_coefficients, image_width, image_height) and ROS camera_info YAML. Errors name the file and
// field.
#pragma once

#include <string>

#include "problems/camera_model.h"

namespace cellcal {

enum class IntrinsicsFormat { kAuto, kOpenCv, kRos };

// `display_name` is how the file is named in error messages. kAuto: a file starting with "%YAML:1.0" or
// "<?xml" is OpenCV FileStorage, anything else ROS camera_info.
CameraIntrinsics ReadIntrinsicsFile(const std::string& path,
                                    IntrinsicsFormat format,
                                    const std::string& display_name);

}  // namespace cellcal
