// The clock-offset family (clock_offsets.h): one unknown per camera but the reference, its clock offset in
// seconds (or snapshot id steps when paired by index), started at 0. It has no residuals of its own: the
// reprojection family moves each view of the moving board along the board's motion by its camera's offset.
#include "solver/clock_offsets.h"
#include "solver/families/families.h"

namespace cellcal {
namespace {

class ClockOffset : public ResidualFamily {
 public:
  const char* name() const override { return "clock offset"; }

  void RegisterUnknowns(const CellProblem& cp,
                        const SolveOptions& opt,
                        const std::vector<CameraIntrinsics>&,
                        ParameterTable* table) const override {
    const auto model = ClockModelOf(cp, opt);
    if (!model) return;
    for (int c : model->cameras) {
      ParameterBlock b;
      b.kind = kClockOffsetKind;
      b.owner = c;
      b.label = "clock_offset/" + cp.cell().cameras[c].name;
      b.ambient = 1;
      b.row_names = {model->by_index ? "dt_snapshots" : "dt_s"};
      table->Add(std::move(b), {0.0});
    }
  }

  void AddResiduals(BuildContext*) const override {}
};

}  // namespace

std::shared_ptr<const ResidualFamily> ClockOffsetFamily() { return std::make_shared<ClockOffset>(); }

}  // namespace cellcal
