// Implementation of the words for unobservable directions (see observability.h).
#include "solver/observability.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "solver/closed_form.h"

namespace cellcal {
namespace {

// Why a hand-eye direction may be undetermined, from the robot motions of the snapshots the camera saw.
std::string RobotMotionDiagnosis(const CellProblem& cp, int camera) {
  const std::string degenerate = DegenerateMotion(ReportedFlangePosesSeenBy(cp, camera));
  return degenerate.empty() ? "the robot motions do not determine it" : degenerate;
}

// Images in which the frame's camera or target appears.
int ImagesOf(const CellProblem& cp, const FrameInfo& f) {
  std::set<int> images;
  for (const TargetView& v : cp.views()) {
    const int camera = cp.images()[v.image].camera;
    if ((f.camera >= 0 && camera == f.camera) || (f.target >= 0 && v.target == f.target))
      images.insert(v.image);
  }
  return static_cast<int>(images.size());
}

}  // namespace

std::string DescribeUnobservable(const CellProblem& cp,
                                 const std::vector<CovarianceBlock>& statics,
                                 const Eigen::VectorXd& v) {
  std::vector<std::pair<double, size_t>> shares;
  for (size_t b = 0; b < statics.size(); ++b)
    shares.emplace_back(v.segment(statics[b].column, statics[b].tangent).norm(), b);
  std::sort(shares.rbegin(), shares.rend());
  std::string text;
  for (const auto& [share, index] : shares) {
    if (share < 0.3 * shares[0].first) break;
    const CovarianceBlock& b = statics[index];
    std::string part = b.label;
    if (b.pose) {
      const Eigen::VectorXd d = b.to_report * v.segment(b.column, b.tangent);
      const Eigen::Vector3d r = d.head<3>(), t = d.tail<3>();
      const bool rot = r.norm() > t.norm();
      const Eigen::Vector3d dir = (rot ? r : t).normalized();
      const FrameInfo& f = cp.frame(b.frame);
      char buf[200];
      std::snprintf(buf, sizeof(buf), ": %s (%.2f, %.2f, %.2f) in %s",
                    rot ? "rotation about" : "translation along", dir.x(), dir.y(), dir.z(),
                    f.parent.ToString().c_str());
      part += buf;
      std::string why;
      if (f.kind == FrameKind::kHandEye)
        why = RobotMotionDiagnosis(cp, f.camera);
      else if (ImagesOf(cp, f) <= 1)
        why = "it is seen in a single image";
      if (!why.empty()) part += " — " + why;
    }
    text += (text.empty() ? "" : "; together with ") + part;
  }
  return "not determined: " + text;
}

}  // namespace cellcal
