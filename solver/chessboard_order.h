// Chessboard numbering from the geometry. A detector can number a chessboard's corners from either end; where
// the board's colours do not tell the ends apart (cols + rows even), views rolled by more than 90 degrees
// come out reversed. Relabels (id -> n - 1 - id) the views whose numbering disagrees with the others, judged
// by their reprojection under the automatic initialisation.
#pragma once

#include "problems/cell.h"

namespace cellcal {

// Returns how many views were relabelled (0 when the dataset cannot be initialised). The observations come
// back grouped image by image.
int HarmonizeChessboardOrder(Dataset* dataset);

}  // namespace cellcal
