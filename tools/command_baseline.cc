// `cellcal baseline --dataset=DIR --out=FILE [--method=per_marker|per_image]`: the averaging baseline,
// written in the result schema (frames) with the empirical spread of every average and the coarse (global)
// object poses.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "io/dataset_io.h"
#include "io/result_io.h"
#include "io/text_format.h"
#include "solver/baseline.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {

int RunBaselineCommand() {
  RequireFlags({"dataset", "out"}, "cellcal baseline --dataset=DIR --out=FILE");
  CheckOutputFile(FLAGS_out, "--out");
  BaselineOptions opt;
  int method = 0;
  if (!ParseBaselineMethodFlag(&method)) return kExitBadInput;
  opt.method = method == 1 ? BaselineOptions::Method::kPerImage : BaselineOptions::Method::kPerMarker;
  const BaselineResult r =
      RunBaseline(CellProblem(WithoutUnobservedSnapshots(ReadDataset(FLAGS_dataset))), opt);
  Truth t;
  t.frames = r.frames;
  t.provenance["dataset"] = FLAGS_dataset;
  t.provenance["method"] = "baseline " + FLAGS_method;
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
  WriteFileAtomically(FLAGS_out, o.str());
  std::printf("baseline (%s) of %s: %zu frames estimated", FLAGS_method.c_str(), FLAGS_dataset.c_str(),
              r.frames.frames.size());
  for (const auto& n : r.notes) std::printf("\n  note: %s", n.c_str());
  std::printf("\nresult written to %s\n", FLAGS_out.c_str());
  return kExitOk;
}

}  // namespace cellcal
