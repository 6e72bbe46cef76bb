// Target specification strings of the command line (`cellcal intrinsics --target=...`) and the image files a
// directory or a glob pattern names.
#pragma once

#include <string>
#include <vector>

#include "problems/targets.h"

namespace cellcal {

// "chessboard:COLSxROWS:SQUARE_M" (inner corners, square side in metres), e.g. chessboard:9x6:0.025;
// "charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICTIONARY", e.g. charuco:5x7:0.04:0.02:DICT_6X6_250;
// "circle_grid:COLSxROWS:SPACING_M" and "asymmetric_circle_grid:COLSxROWS:SPACING_M" (circle centres and
// their spacing, as the circle grids of cell.yaml).
// Throws InputError naming `flag` on a malformed spec.
TargetGeometry ParseTargetSpec(const std::string& spec, const std::string& flag);

// Image files named by a directory (every .png/.jpg/.jpeg/.bmp/.tif/.tiff in it, sorted) or a glob pattern;
// a video among them (.mp4/.avi/.mov/.mkv/.webm/.m4v) stands for every `frame_step`-th of its frames
// ("FILE#N", image_source.h). Throws InputError naming `flag` when nothing matches.
std::vector<std::string> ListImages(const std::string& dir_or_glob,
                                    const std::string& flag,
                                    int frame_step = 1);

}  // namespace cellcal
