// `cellcal export --result=FILE --format=F [--out=FILE_OR_DIR]`: the frames of a result in the formats where
// they are used (docs/export.md): json, urdf, xacro, ros, camera_info, kalibr, easy_handeye, abb, kuka,
// ur, fanuc.
#include <filesystem>
#include <iostream>

#include "io/atomic_file.h"
#include "io/export.h"
#include "problems/errors.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(
    format,
    "",
    "json, urdf, xacro, ros, camera_info, kalibr, easy_handeye, abb, kuka, ur, fanuc or dh_deltas (the "
    "arm's DH corrections of a solve with its kinematic model)");
DEFINE_string(base_frame,
              "base",
              "the link (ROS frame) of cellcal's world: the frame the controller reports flange poses in "
              "(ROS-Industrial's base, REP 199; on a UR, base_link is rotated by pi about z from it)");
DEFINE_string(tool_frame, "tool0", "the link (ROS frame) of the flange (ROS-Industrial's tool0)");
DEFINE_string(base_link, "", "the same as --base_frame (its former name)");
DEFINE_string(flange_link, "", "the same as --tool_frame (its former name)");
DEFINE_bool(camera_links,
            true,
            "URDF, xacro and ROS: each camera as NAME_link (x forward, y left, z up) with NAME_optical_frame "
            "below it, the chain camera drivers publish (--nocamera_links: the optical frame alone)");

namespace cellcal {
namespace {

// A frame name from its flag or its former name; both given and different is refused.
std::string FrameFlag(const char* flag,
                      const std::string& value,
                      const char* former,
                      const std::string& old) {
  if (!FlagGiven(former)) return value;
  if (FlagGiven(flag) && value != old)
    throw InputError(std::string("--") + former + "=" + old + " and --" + flag + "=" + value +
                     ": give one (--" + former + " is the former name of --" + flag + ")");
  return old;
}

ExportOptions OptionsFromFlags() {
  ExportOptions opt;
  opt.base_link = FrameFlag("base_frame", FLAGS_base_frame, "base_link", FLAGS_base_link);
  opt.flange_link = FrameFlag("tool_frame", FLAGS_tool_frame, "flange_link", FLAGS_flange_link);
  opt.camera_body_links = FLAGS_camera_links;
  for (const auto& [flag, value] :
       {std::make_pair("base_frame", opt.base_link), std::make_pair("tool_frame", opt.flange_link)})
    if (value.empty() || value.find_first_of(" \t\"<>&'") != std::string::npos)
      throw InputError(std::string("--") + flag + "=" + value +
                       ": expected a link name without spaces, quotes or <>&");
  return opt;
}

int Run() {
  const ExportOptions opt = OptionsFromFlags();
  const bool directory = ExportWritesDirectory(FLAGS_format);
  if (directory && FLAGS_out.empty())
    throw InputError("--format=" + FLAGS_format +
                     " writes several files: give --out=DIR, the folder to write them into");
  if (!directory && !FLAGS_out.empty()) CheckOutputFile(FLAGS_out, "--out");
  if (directory && std::filesystem::exists(FLAGS_out) && !std::filesystem::is_directory(FLAGS_out))
    throw InputError("--out=" + FLAGS_out + ": exists and is not a folder");
  const std::map<std::string, std::string> files = ExportFiles(FLAGS_result, FLAGS_format, opt);
  if (!directory) {
    if (FLAGS_out.empty()) {
      std::cout << files.at("");
      return kExitOk;
    }
    WriteFileAtomically(FLAGS_out, files.at(""));
    std::cerr << "exported " << FLAGS_result << " as " << FLAGS_format << " -> " << FLAGS_out << "\n";
    return kExitOk;
  }
  std::filesystem::create_directories(FLAGS_out);
  for (const auto& [name, text] : files)
    WriteFileAtomically((std::filesystem::path(FLAGS_out) / name).string(), text);
  std::cerr << "exported " << FLAGS_result << " as " << FLAGS_format << ": " << files.size() << " files -> "
            << FLAGS_out << "\n";
  return kExitOk;
}

}  // namespace

Command ExportCommand() {
  return {
      "export",
      "the frames of a result for URDF, ROS, camera drivers, Kalibr and robot controllers, or as JSON",
      {ResultFlag("the result file of cellcal solve"),
       Flag("format", "=json|urdf|xacro|ros|camera_info|kalibr|easy_handeye|abb|kuka|ur|fanuc|dh_deltas")
           .Required(),
       OutFlag(
           "=FILE_OR_DIR",
           "the file to write (json, urdf, xacro, kalibr, abb, kuka, ur, fanuc; printed to stdout without "
           "it) or the folder (ros, camera_info, easy_handeye)",
           /*optional=*/true),
       Flag("base_frame", "=NAME"), Flag("tool_frame", "=NAME"), Flag("camera_links"),
       Flag("base_link", "=NAME").Placeholder(), Flag("flange_link", "=NAME").Placeholder()},
      Run};
}

}  // namespace cellcal
