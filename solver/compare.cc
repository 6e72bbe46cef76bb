// Implementation of CompareFrames (see compare.h).
#include "solver/compare.h"

#include <unordered_map>

#include "solver/covariance.h"

namespace cellcal {

std::vector<FrameError> CompareFrames(const FrameSet& truth, const FrameSet& result) {
  std::unordered_map<std::string, const Frame*> by_name;
  for (const Frame& f : result.frames) by_name[f.name] = &f;
  std::vector<FrameError> out;
  for (const Frame& t : truth.frames) {
    auto it = by_name.find(t.name);
    if (it == by_name.end()) continue;
    const Pose& a = t.parent_from_frame;
    const Pose& b = it->second->parent_from_frame;
    FrameError e{t.name, t.kind, (b.translation - a.translation).norm() * 1e3,
                 RadToDeg(RotationAngle(a.rotation.conjugate() * b.rotation)), std::nullopt};
    if (it->second->covariance) e.nees = Nees(TangentError(a, b), *it->second->covariance);
    out.push_back(e);
  }
  return out;
}

}  // namespace cellcal
