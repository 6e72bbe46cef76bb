// Camera intrinsics from the files users have: OpenCV FileStorage (YAML or XML; camera_matrix,
// distortion_coefficients, image_width, image_height) and ROS camera_info YAML. Errors name the file and
// field.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "problems/camera_model.h"

namespace cellcal {

enum class IntrinsicsFormat { kAuto, kOpenCv, kRos, kVisp };

// `display_name` is how the file is named in error messages. kAuto: a file starting with "%YAML:1.0" or
// "<?xml" is OpenCV FileStorage, or ViSP's camera XML (vpXmlParserCamera: <root><camera>) when it holds a
// <camera> element; anything else ROS camera_info. `covariance`, when given, receives the
// file's `intrinsics_covariance` (OpenCV files written by cellcal intrinsics) or nothing.
CameraIntrinsics ReadIntrinsicsFile(const std::string& path,
                                    IntrinsicsFormat format,
                                    const std::string& display_name,
                                    std::optional<Eigen::MatrixXd>* covariance = nullptr);

// The images that the calibration which wrote an OpenCV intrinsics file flagged as outliers and still used
// (`flagged_images_used`, which cellcal intrinsics writes); empty for any other file.
std::vector<std::string> ReadFlaggedImages(const std::string& path);

// A ROS camera_info YAML (plumb_bob for up to 5 coefficients, rational_polynomial for 8); none when the
// distortion has coefficients ROS cannot hold (thin prism, tilt: nonzero beyond the 8th).
std::optional<std::string> RosCameraInfoText(const CameraIntrinsics& intrinsics,
                                             const std::string& camera_name);

}  // namespace cellcal
