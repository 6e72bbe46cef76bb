// The table of unknowns (see parameter_table.h): registration and lookup.
#include "solver/parameter_table.h"

#include <stdexcept>

#include "problems/pose_block.h"

namespace cellcal {

int ParameterTable::Add(ParameterBlock block, const std::vector<double>& values) {
  if (static_cast<int>(values.size()) != block.ambient)
    throw std::logic_error("parameter " + block.label + ": " + std::to_string(values.size()) +
                           " values for an ambient size of " + std::to_string(block.ambient));
  const int index = size();
  if (!index_.emplace(std::make_pair(block.kind, block.owner), index).second)
    throw std::logic_error("parameter " + block.label + " (" + block.kind + " " +
                           std::to_string(block.owner) + ") registered twice");
  block.offset = static_cast<int>(values_.size());
  values_.insert(values_.end(), values.begin(), values.end());
  blocks_.push_back(std::move(block));
  return index;
}

std::vector<double> ParameterTable::Values(int index) const {
  const double* d = data(index);
  return std::vector<double>(d, d + blocks_[index].ambient);
}

std::optional<int> ParameterTable::Find(const ParameterKind& kind, int owner) const {
  const auto it = index_.find({kind, owner});
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::vector<Pose> ParameterTable::Poses() const {
  std::vector<Pose> out;
  for (int i = 0; i < size() && blocks_[i].kind == kPoseKind; ++i) out.push_back(FromBlock(data(i)));
  return out;
}

std::vector<CameraIntrinsics> ParameterTable::Intrinsics(
    const std::vector<CameraIntrinsics>& declared) const {
  std::vector<CameraIntrinsics> out = declared;
  for (size_t c = 0; c < out.size(); ++c)
    if (const auto b = Find(kIntrinsicsKind, static_cast<int>(c)))
      out[c] = FromIntrinsicsBlock(data(*b), out[c]);
  return out;
}

bool ParameterTable::SameValues(const ParameterTable& other) const {
  if (blocks_.size() != other.blocks_.size() || values_ != other.values_) return false;
  for (size_t i = 0; i < blocks_.size(); ++i)
    if (blocks_[i].constant != other.blocks_[i].constant || blocks_[i].offset != other.blocks_[i].offset)
      return false;
  return true;
}

void ParameterTable::CopyValuesFrom(const ParameterTable& other) {
  for (int i = 0; i < size(); ++i)
    if (const auto j = other.Find(blocks_[i].kind, blocks_[i].owner))
      if (other.block(*j).ambient == blocks_[i].ambient)
        std::copy(other.data(*j), other.data(*j) + blocks_[i].ambient, data(i));
}

IntrinsicsBlock ToIntrinsicsBlock(const CameraIntrinsics& in) {
  IntrinsicsBlock b{};
  b[0] = in.fx_px, b[1] = in.fy_px, b[2] = in.cx_px, b[3] = in.cy_px;
  for (size_t i = 0; i < in.distortion.size(); ++i) b[4 + i] = in.distortion[i];
  return b;
}

CameraIntrinsics FromIntrinsicsBlock(const double* b, CameraIntrinsics in) {
  in.fx_px = b[0], in.fy_px = b[1], in.cx_px = b[2], in.cy_px = b[3];
  for (size_t i = 0; i < in.distortion.size(); ++i) in.distortion[i] = b[4 + i];
  return in;
}

PoseFreedom FrameFreedom(const CellProblem& problem, FrameId id) {
  const FrameInfo& f = problem.frame(id);
  PoseFreedom none;
  none.rotation = false;
  none.translation = {false, false, false};
  if (f.constant) return none;
  if (f.kind == FrameKind::kFlange) return FreedomFromCovariance(problem.cell().robot.NoiseCovariance());
  if (f.kind == FrameKind::kTarget && problem.cell().targets[f.target].prior == OffsetPrior::kPrior)
    return FreedomFromCovariance(problem.cell().targets[f.target].PriorCovariance());
  return PoseFreedom();
}

}  // namespace cellcal
