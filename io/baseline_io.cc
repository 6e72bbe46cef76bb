// The result file of `cellcal baseline` (io/baseline_io.h).
#include "io/baseline_io.h"

#include <sstream>

#include "io/frame_file.h"
#include "io/text_format.h"

namespace cellcal {

std::string BaselineYamlText(const BaselineResult& r, const std::string& dataset, const std::string& method) {
  Truth t;
  t.frames = r.frames;
  t.provenance["dataset"] = dataset;
  t.provenance["method"] = "baseline " + method;
  std::ostringstream o;
  o << TruthYamlText(t, "result");
  auto vec = [](const Eigen::Vector3d& v) {
    return "[" + FormatDouble(v.x()) + ", " + FormatDouble(v.y()) + ", " + FormatDouble(v.z()) + "]";
  };
  o << "baseline:\n  global_objects:\n";
  for (const auto& [name, p] : r.global_objects) {
    const Eigen::Quaterniond q = p.rotation;
    o << "    - {name: \"" << name << "\", pose: {translation_m: " << vec(p.translation)
      << ", quaternion_wxyz: [" << FormatDouble(q.w()) << ", " << FormatDouble(q.x()) << ", "
      << FormatDouble(q.y()) << ", " << FormatDouble(q.z()) << "]}}\n";
  }
  o << "  spread:\n";
  for (const auto& [name, s] : r.spread)
    o << "    - {frame: \"" << name << "\", samples: " << s.samples
      << ", translation_std_mm: " << vec(s.translation_std_mm)
      << ", rotation_rms_deg: " << FormatDouble(s.rotation_rms_deg) << "}\n";
  o << "  notes:" << (r.notes.empty() ? " []" : "") << "\n";
  for (const auto& n : r.notes) o << "    - \"" << n << "\"\n";
  return o.str();
}

}  // namespace cellcal
