// A ball followed by fixed calibrated cameras (solver/localise/track.h).
#include "solver/localise/track.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "problems/errors.h"

namespace cellcal {
namespace {

// Shortest round-trip, as the files write numbers.
std::string Shortest(double v) {
  char buf[64];
  return std::string(buf, std::to_chars(buf, buf + sizeof(buf), v).ptr);
}

class Pairing {
 public:
  Pairing(const std::vector<BallSequence>& sequences, double fps, const std::map<int, double>& offsets)
      : seq_(sequences), fps_(fps), ref_offset_(OffsetOf(offsets, sequences[0].camera)) {}

  static double OffsetOf(const std::map<int, double>& offsets, int camera) {
    const auto o = offsets.find(camera);
    return o == offsets.end() ? 0.0 : o->second;
  }

  // The first camera's frame k: the instant every camera is paired at.
  double InstantTime(size_t k) const { return k / fps_ + ref_offset_; }

  // The detections of the sequences `which` at every instant with these offsets; `overlapping`: the instants
  // covered by the frames of two cameras or more.
  std::vector<Detection> Detections(const std::vector<size_t>& which,
                                    const std::map<int, double>& offsets,
                                    long* overlapping) const {
    std::vector<Detection> out;
    *overlapping = 0;
    for (size_t k = 0; k < seq_[0].centres_px.size(); ++k) {
      int cameras = 1;
      for (size_t i : which) {
        bool covered = true;
        std::optional<Eigen::Vector2d> uv = seq_[0].centres_px[k];
        if (i != 0) {
          uv = At(seq_[i], InstantTime(k), OffsetOf(offsets, seq_[i].camera), &covered);
          cameras += covered;
        }
        if (!uv) continue;
        Detection d;
        d.id = "ball";
        d.frame = static_cast<long>(k);
        d.time_s = InstantTime(k);
        d.camera = seq_[i].camera;
        d.uv_px = *uv;
        out.push_back(d);
      }
      *overlapping += cameras >= 2;
    }
    return out;
  }

 private:
  // A sequence at `time`: whether its frames cover it, and the interpolated ball if both frames have it.
  std::optional<Eigen::Vector2d> At(const BallSequence& s, double time, double offset, bool* covered) const {
    const double f = (time - offset) * fps_;
    const long k0 = static_cast<long>(std::floor(f + 1e-9));
    const double w = std::max(0.0, f - k0);
    const long k1 = w < 1e-9 ? k0 : k0 + 1;
    *covered = k0 >= 0 && k1 < static_cast<long>(s.centres_px.size());
    if (!*covered || !s.centres_px[k0] || !s.centres_px[k1]) return std::nullopt;
    return Eigen::Vector2d((1 - w) * *s.centres_px[k0] + w * *s.centres_px[k1]);
  }

  const std::vector<BallSequence>& seq_;
  double fps_, ref_offset_;
};

// Sequence i's offset against the first: the one that makes the two cameras' triangulations agree best.
TimeOffsetEstimate EstimateOffset(const Calibration& cal,
                                  const Pairing& pairing,
                                  const std::vector<BallSequence>& seq,
                                  size_t i,
                                  const std::map<int, double>& offsets,
                                  const TrackOptions& opt) {
  const LocalisationOptions& lo = opt.localisation;
  const double cap = lo.triangulation.gate_sigmas * lo.triangulation.gate_sigmas;
  auto cost = [&](double offset, long* points) {
    std::map<int, double> trial = offsets;
    trial[seq[i].camera] = offset;
    long overlap = 0;
    double chi2 = 0;
    *points = 0;
    for (const LocalisedPoint& p : Localise(cal, pairing.Detections({0, i}, trial, &overlap), lo)) {
      if (p.point.used.size() != 2 || p.point.status == TriangulatedPoint::Status::kFailed) continue;
      double c = 0;
      for (int v : p.point.used) c += p.point.view_error_sigmas[v] * p.point.view_error_sigmas[v];
      chi2 += std::min(c, cap);
      ++*points;
    }
    return chi2;
  };
  return EstimateTimeOffset(cost, Pairing::OffsetOf(offsets, seq[i].camera), 1.0 / opt.fps);
}

long PairedInstants(const std::vector<Detection>& detections) {
  std::map<long, int> per_instant;
  for (const Detection& d : detections) ++per_instant[d.frame];
  long paired = 0;
  for (const auto& [k, n] : per_instant) paired += n >= 2;
  return paired;
}

}  // namespace

BallTrack TrackBall(const Calibration& cal, const std::vector<BallSequence>& seq, const TrackOptions& opt) {
  std::map<int, double> offsets = opt.time_offsets_s;
  const Pairing pairing(seq, opt.fps, offsets);
  std::vector<size_t> all(seq.size());
  for (size_t i = 0; i < seq.size(); ++i) all[i] = i;
  long overlapping = 0;
  pairing.Detections(all, offsets, &overlapping);
  if (overlapping == 0 && !opt.estimate_time_offsets)
    throw InputError("--images: no frame of " + cal.cameras[seq[0].camera].name +
                     " overlaps in time with the frames of another camera (at --fps=" + Shortest(opt.fps) +
                     "); check --fps and --time_offset");
  BallTrack t;
  for (size_t i = 1; opt.estimate_time_offsets && i < seq.size(); ++i) {
    const TimeOffsetEstimate e = EstimateOffset(cal, pairing, seq, i, offsets, opt);
    const std::string name = cal.cameras[seq[i].camera].name;
    if (!e.found)
      throw InputError("--estimate_time_offset: camera " + name + ": " + e.message +
                       "; declare its offset with --time_offset=" + name + ":SECONDS");
    offsets[seq[i].camera] = e.offset_s;
    t.offsets.push_back({seq[i].camera, e});
  }
  t.detections = pairing.Detections(all, offsets, &overlapping);
  t.instants = static_cast<long>(seq[0].centres_px.size());
  t.paired = PairedInstants(t.detections);
  t.points = Localise(cal, t.detections, opt.localisation);
  for (const LocalisedPoint& p : t.points)
    t.triangulated += p.point.status == TriangulatedPoint::Status::kPoint;
  if (opt.smoothing) t.smoothed = SmoothTrajectory(t.points, *opt.smoothing);
  return t;
}

double NoiseFactor(const std::vector<LocalisedPoint>& points) {
  double chi2 = 0, dof = 0;
  for (const LocalisedPoint& p : points) {
    if (p.point.status != TriangulatedPoint::Status::kPoint || p.point.used.size() < 3) continue;
    for (int v : p.point.used) chi2 += p.point.view_error_sigmas[v] * p.point.view_error_sigmas[v];
    dof += 2.0 * p.point.used.size() - 3;
  }
  return dof > 0 ? std::sqrt(chi2 / dof) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace cellcal
