// Runs independent work items on every core: the one parallel-for of problems/parallel.h with every core.
#pragma once

#include "problems/parallel.h"

namespace cellcal {

template <typename Work>
void ForEachOnAllCores(size_t count, const Work& work) {
  ParallelFor(count, 0, work);
}

}  // namespace cellcal
