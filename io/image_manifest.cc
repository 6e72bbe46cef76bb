// Implementation of the image manifest reader (see image_manifest.h).
#include "io/image_manifest.h"

#include <filesystem>
#include <set>

#include "io/csv_reader.h"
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
                     "missing field (an image manifest: {manifest: FILE} or {pattern: P, camera: NAME})");
  images->CheckKeys({"manifest", "pattern", "camera"});
  std::vector<ImageEntry> out;
  auto resolve = [&](const std::string& f) {
    return fs::path(f).is_absolute() ? f : (fs::path(dir) / f).string();
  };
  ErrorCollector errors;
  if (images->Has("pattern")) {
    const YamlField pf = images->Get("pattern");
    const std::string pattern = pf.AsString();
    if (pattern.find("{snapshot}") == std::string::npos)
      pf.Fail("expected a file name pattern containing {snapshot}");
    const YamlField cf = images->Get("camera");
    const int camera = d.cell.CameraIndex(cf.AsString());
    if (camera < 0) cf.Fail("unknown camera '" + cf.AsString() + "'");
    for (size_t k = 0; k < d.snapshots.size(); ++k) {
      std::string f = pattern;
      f.replace(f.find("{snapshot}"), 10, std::to_string(d.snapshots[k].id));
      out.push_back({static_cast<int>(k), camera, resolve(f)});
    }
  } else {
    const YamlField mf = images->Get("manifest");
    const CsvFile file = LoadText(resolve(mf.AsString()));
    std::set<std::pair<int, int>> seen;
    ForEachRow(
        file, {"snapshot", "camera", "file"}, &errors, [&](int line, const std::vector<std::string_view>& f) {
          const auto id = ParseInt(f[0]);
          const int k = id ? d.SnapshotIndex(static_cast<int>(*id)) : -1;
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
    if (!fs::exists(e.path))
      errors.Add(InputError::Format(
          e.path, 0, "", "image file does not exist (named by the image manifest of " + cell_path + ")"));
  errors.ThrowIfAny();
  return out;
}

}  // namespace cellcal
