// Tests of the ball's track from camera sequences (solver/localise/track.h): the instants are the first
// camera's frames and every other camera's ball is interpolated between its two frames around each instant on
// its own clock; sequences that never overlap in time are refused; a camera's clock offset is estimated back
// from the ball's views; the noise factor of the triangulated points.
#include "solver/localise/track.h"

#include <gtest/gtest.h>

#include <cmath>

#include "problems/errors.h"
#include "solver/localise/ball_tracking.h"

namespace cellcal {
namespace {

// Every camera's simulated detections as a sequence of ball centres per frame.
std::vector<BallSequence> Sequences(const BallTrackingSimulation& sim) {
  std::vector<BallSequence> out(sim.calibration.cameras.size());
  for (size_t c = 0; c < out.size(); ++c) {
    out[c].camera = static_cast<int>(c);
    out[c].centres_px.resize(sim.seen_at[c].size());
  }
  for (const Detection& d : sim.detections) out[d.camera].centres_px[d.frame] = d.uv_px;
  return out;
}

TEST(Track, SynchronousCamerasPairFrameByFrame) {
  const BallTrackingSimulation sim = SimulateBallTracking(5, BallTrackingOptions());
  const std::vector<BallSequence> seq = Sequences(sim);
  const BallTrack t = TrackBall(sim.calibration, seq, TrackOptions());
  // No offsets: every detection is a frame's own centre, at k / fps.
  ASSERT_EQ(t.detections.size(), sim.detections.size());
  for (const Detection& d : t.detections) {
    ASSERT_TRUE(seq[d.camera].centres_px[d.frame]);
    EXPECT_EQ(d.uv_px, *seq[d.camera].centres_px[d.frame]);
    EXPECT_DOUBLE_EQ(d.time_s, d.frame / 30.0);
  }
  EXPECT_EQ(t.instants, static_cast<long>(seq[0].centres_px.size()));
  EXPECT_GT(t.paired, t.instants / 2);
  EXPECT_EQ(t.points.size(), Localise(sim.calibration, sim.detections, LocalisationOptions()).size());
  EXPECT_TRUE(t.smoothed.empty());
}

TEST(Track, AnotherCamerasBallIsInterpolatedOnItsOwnClock) {
  const BallTrackingSimulation sim = SimulateBallTracking(5, BallTrackingOptions());
  const std::vector<BallSequence> seq = Sequences(sim);
  TrackOptions opt;
  opt.time_offsets_s[1] = 0.5 / opt.fps;  // camera 1's frame k is half a frame after camera 0's
  const BallTrack t = TrackBall(sim.calibration, seq, opt);
  int checked = 0;
  for (const Detection& d : t.detections) {
    if (d.camera != 1) continue;
    // Instant k lies halfway between camera 1's frames k - 1 and k.
    const auto& a = seq[1].centres_px[d.frame - 1];
    const auto& b = seq[1].centres_px[d.frame];
    ASSERT_TRUE(a && b) << d.frame;
    EXPECT_LT((d.uv_px - 0.5 * (*a + *b)).norm(), 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(Track, SequencesThatNeverOverlapAreRefused) {
  const BallTrackingSimulation sim = SimulateBallTracking(5, BallTrackingOptions());
  TrackOptions opt;
  for (int c = 1; c < 3; ++c) opt.time_offsets_s[c] = 100.0;
  try {
    TrackBall(sim.calibration, Sequences(sim), opt);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("overlaps in time"), std::string::npos) << e.what();
  }
}

TEST(Track, AClockOffsetIsEstimatedBack) {
  BallTrackingOptions bo;
  bo.time_offsets_s = {0, 0.012, 0};
  const BallTrackingSimulation sim = SimulateBallTracking(8, bo);
  TrackOptions opt;
  opt.estimate_time_offsets = true;
  opt.smoothing = SmootherOptions();
  const BallTrack t = TrackBall(sim.calibration, Sequences(sim), opt);
  ASSERT_EQ(t.offsets.size(), 2u);
  EXPECT_EQ(t.offsets[0].camera, 1);
  EXPECT_TRUE(t.offsets[0].estimate.found);
  EXPECT_NEAR(t.offsets[0].estimate.offset_s, 0.012, 3 * t.offsets[0].estimate.sigma_s + 1e-4);
  EXPECT_NEAR(t.offsets[1].estimate.offset_s, 0.0, 3 * t.offsets[1].estimate.sigma_s + 1e-4);
  EXPECT_FALSE(t.smoothed.empty());
}

TEST(Track, NoiseFactorIsTheRmsOfTheErrorsPerDegreeOfFreedom) {
  LocalisedPoint p;
  p.point.status = TriangulatedPoint::Status::kPoint;
  p.point.used = {0, 1, 2};
  p.point.view_error_sigmas = {1.0, 2.0, 2.0};
  // chi2 = 1 + 4 + 4 = 9 over 2 * 3 - 3 = 3 degrees of freedom.
  EXPECT_DOUBLE_EQ(NoiseFactor({p}), std::sqrt(3.0));
  p.point.used = {0, 1};  // two views: no redundancy to measure
  EXPECT_TRUE(std::isnan(NoiseFactor({p})));
}

}  // namespace
}  // namespace cellcal
