// Sub-pixel corners of a square marker from its edges. A marker's corners are convex corners of a dark square
// on a light margin (or the reverse); a gradient-based corner refiner (cv::cornerSubPix) pulls them toward
// the dark side under blur, by 0.3-0.5 px on markers of 15-60 px here, which makes every marker look smaller
// than it is and every camera farther away. The edges are not biased: each side's edge is located along its
// normal at the maximum of the intensity gradient (sub-pixel, by a parabola), a line is fitted to each side,
// and the corners are the intersections of adjacent lines. With the camera's intrinsics the lines are fitted
// where they are straight, in undistorted coordinates (a strongly distorting lens bends a marker's sides).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "problems/camera_model.h"

namespace cellcal {

// Refines the 4 corners of one marker in an 8-bit grey image; `cells` is the number of bit cells along a side
// (the marker's bits plus its two border cells), which bounds how far from the border edge the search may go.
// Corners that cannot be refined (a side too short, an edge not found) keep their value.
void RefineMarkerCornersByEdges(const cv::Mat& grey,
                                int cells,
                                const CameraIntrinsics* intrinsics,
                                std::vector<cv::Point2f>* corners);

}  // namespace cellcal
