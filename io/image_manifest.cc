// Implementation of the image manifest reader (see image_manifest.h).
#include "io/image_manifest.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "io/csv_reader.h"
#include "io/image_source.h"
#include "io/text_format.h"
#include "io/yaml_field.h"

namespace cellcal {
namespace fs = std::filesystem;

std::vector<ImageEntry> ReadImageManifest(const std::string& dir, const Dataset& d) {
  const std::string cell_path = (fs::path(dir) / "cell.yaml").string();
  const YamlField root = YamlField::Load(cell_path, cell_path);
  const auto images = root.Find("images");
  if (!images)
    throw InputError(cell_path, root.line(), "images",
                     "missing field (an image manifest: {manifest: FILE}, {pattern: P, camera: NAME} or "
                     "{per_camera: DIR})");
  images->CheckKeys({"manifest", "pattern", "camera", "per_camera", "frame_step"});
  const int forms = images->Has("manifest") + images->Has("pattern") + images->Has("per_camera");
  if (forms != 1) images->Fail("give exactly one of manifest, pattern (with camera) or per_camera");
  int frame_step = 1;
  if (auto step = images->Find("frame_step")) {
    frame_step = step->AsInt();
    if (frame_step < 1) step->Fail("expected an integer >= 1 (use every N-th frame)");
  }
  std::vector<ImageEntry> out;
  auto resolve = [&](const std::string& f) {
    return fs::path(f).is_absolute() ? f : (fs::path(dir) / f).string();
  };
  ErrorCollector errors;
  if (images->Has("per_camera")) {
    // DIR/NAME/ (a folder of images, in name order) or DIR/NAME.mp4 (a video, in frame order) per camera;
    // the i-th image of every camera belongs to the i-th snapshot of the snapshots file.
    const YamlField pc = images->Get("per_camera");
    const std::string root_dir = resolve(pc.AsString());
    if (!fs::is_directory(root_dir)) pc.Fail("'" + root_dir + "' is not a directory");
    for (size_t c = 0; c < d.cell.cameras.size(); ++c) {
      const std::string& name = d.cell.cameras[c].name;
      std::vector<std::string> frames;
      if (fs::is_directory(fs::path(root_dir) / name)) {
        for (const auto& e : fs::directory_iterator(fs::path(root_dir) / name))
          if (e.is_regular_file() && IsImageFile(e.path().string())) frames.push_back(e.path().string());
        std::sort(frames.begin(), frames.end(), NaturalLess);
        std::vector<std::string> kept;
        for (size_t i = 0; i < frames.size(); i += frame_step) kept.push_back(frames[i]);
        frames = kept;
      } else {
        for (const char* ext : {".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v"})
          if (fs::exists(fs::path(root_dir) / (name + ext))) {
            frames = VideoFrameRefs((fs::path(root_dir) / (name + ext)).string(), frame_step);
            break;
          }
      }
      if (frames.empty()) {
        errors.Add(InputError::Format(cell_path, pc.line(), pc.path(),
                                      "no folder " + name + "/ with images and no video " + name +
                                          ".mp4 (or .avi, .mov, .mkv) for camera '" + name + "' in " +
                                          root_dir));
        continue;
      }
      if (frames.size() > d.snapshots.size()) {
        errors.Add(InputError::Format(cell_path, pc.line(), pc.path(),
                                      "camera '" + name + "' has " + std::to_string(frames.size()) +
                                          " images (frame_step " + std::to_string(frame_step) +
                                          ") but the snapshots "
                                          "file lists " +
                                          std::to_string(d.snapshots.size()) +
                                          " snapshots: one snapshot per image is needed"));
        continue;
      }
      for (size_t k = 0; k < frames.size(); ++k)
        out.push_back({static_cast<int>(k), static_cast<int>(c), frames[k]});
    }
  } else if (images->Has("pattern")) {
    const YamlField pf = images->Get("pattern");
    const std::string pattern = pf.AsString();
    const SnapshotField field = FindSnapshotField(pattern);
    if (field.at == std::string::npos)
      pf.Fail(
          "expected a file name pattern containing {snapshot} (or {snapshot:0Nd} for ids zero-padded to N "
          "digits, e.g. image{snapshot:02d}.png for image00.png)");
    const YamlField cf = images->Get("camera");
    const int camera = d.cell.CameraIndex(cf.AsString());
    if (camera < 0) cf.Fail("unknown camera '" + cf.AsString() + "'");
    for (size_t k = 0; k < d.snapshots.size(); ++k) {
      out.push_back(
          {static_cast<int>(k), camera, resolve(WithSnapshotId(pattern, field, d.snapshots[k].id))});
    }
  } else {
    const YamlField mf = images->Get("manifest");
    const CsvFile file = LoadText(resolve(mf.AsString()));
    std::set<std::pair<int, int>> seen;
    ForEachRow(
        file, {"snapshot", "camera", "file"}, &errors, [&](int line, const std::vector<std::string_view>& f) {
          const auto id = ParseInt(f[0]);
          const int k = id && *id >= 0 && *id <= kMaxId ? d.SnapshotIndex(static_cast<int>(*id)) : -1;
          if (k < 0)
            throw InputError(file.name, line, "column snapshot",
                             "unknown snapshot '" + std::string(f[0]) + "' (not in the snapshots file)");
          const int c = d.cell.CameraIndex(std::string(f[1]));
          if (c < 0)
            throw InputError(file.name, line, "column camera", "unknown camera '" + std::string(f[1]) + "'");
          if (!seen.insert({k, c}).second)
            throw InputError(file.name, line, "", "a second image for this snapshot and camera");
          out.push_back({k, c, resolve(std::string(f[2]))});
        });
  }
  for (const ImageEntry& e : out)
    if (!fs::exists(SplitFrameRef(e.path).first))
      errors.Add(InputError::Format(
          e.path, 0, "", "image file does not exist (named by the image manifest of " + cell_path + ")"));
  errors.ThrowIfAny();
  return out;
}

}  // namespace cellcal
