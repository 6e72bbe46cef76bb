// The clock-offset family (clock_offsets.h): per camera but the reference, its clock offset in seconds (or
// snapshot id steps when paired by index) and, with the rolling shutter modelled, its line time (per image
// row; the reference camera then has a block for its line time alone), started at 0. It has no residuals of
// its own: the reprojection family moves each view of the moving board along the board's motion by its
// camera's offset.
#include <ceres/manifold.h>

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
    const bool rolling = opt.rolling_shutter != SolveOptions::RollingShutter::kOff;
    // The reference camera's offset is 0 by definition: a block of its own only for its line time.
    if (rolling) Add(cp, *model, model->reference, {0}, table);
    for (int c : model->cameras)
      Add(cp, *model, c, rolling ? std::vector<int>{} : std::vector<int>{1}, table);
  }

  void AddResiduals(BuildContext*) const override {}

 private:
  // Camera c's block [dt, line time], `held` of them constant.
  static void Add(
      const CellProblem& cp, const ClockModel& model, int c, std::vector<int> held, ParameterTable* table) {
    ParameterBlock b;
    b.kind = kClockOffsetKind;
    b.owner = c;
    b.label = "clock_offset/" + cp.cell().cameras[c].name;
    b.ambient = 2;
    if (!held.empty()) b.new_manifold = [held] { return new ceres::SubsetManifold(2, held); };
    b.row_names = {model.by_index ? "dt_snapshots" : "dt_s",
                   model.by_index ? "line_time_snapshots" : "line_time_s"};
    table->Add(std::move(b), {0.0, 0.0});
  }
};

}  // namespace

std::shared_ptr<const ResidualFamily> ClockOffsetFamily() { return std::make_shared<ClockOffset>(); }

}  // namespace cellcal
