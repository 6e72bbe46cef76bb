// Gauge and solvability checks made before solving: a problem whose frames are not all fixed by measurements,
// priors or a named reference is refused with the reason and the fix, never solved silently (MODEL.md,
// Gauge).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

// The problem cannot be solved as posed; tools map it to exit code 3.
class UnsolvableError : public std::runtime_error {
 public:
  explicit UnsolvableError(std::vector<std::string> reasons)
      : std::runtime_error(Join(reasons)), reasons_(std::move(reasons)) {}
  const std::vector<std::string>& reasons() const { return reasons_; }

 private:
  static std::string Join(const std::vector<std::string>& r) {
    std::string s;
    for (const auto& e : r) s += (s.empty() ? "" : "\n") + e;
    return s;
  }
  std::vector<std::string> reasons_;
};

// Reasons the gauge is not fixed (empty when it is): no robot and no fixed camera or world target to define
// `world`; an object or a board none of whose targets has a CAD prior or a fixed offset; a camera with no
// observations.
std::vector<std::string> GaugeProblems(const Dataset& dataset);

}  // namespace cellcal
