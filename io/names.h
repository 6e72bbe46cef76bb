// Reading back the names the project writes: mounts ("world", "flange", "object/NAME", "board/NAME") and
// frame kinds ("camera", "hand_eye", ...). Only files are parsed this way; the engine works on indices.
#pragma once

#include <optional>
#include <string>

#include "problems/cell.h"

namespace cellcal {

inline std::optional<Mount> ParseMount(const std::string& text) {
  if (text == "world") return Mount{MountKind::kWorld, ""};
  if (text == "flange") return Mount{MountKind::kFlange, ""};
  if (text.rfind("object/", 0) == 0 && text.size() > 7) return Mount{MountKind::kObject, text.substr(7)};
  if (text.rfind("board/", 0) == 0 && text.size() > 6) return Mount{MountKind::kBoard, text.substr(6)};
  return std::nullopt;
}

inline std::optional<FrameKind> ParseFrameKind(const std::string& name) {
  for (FrameKind k : {FrameKind::kCamera, FrameKind::kHandEye, FrameKind::kTarget, FrameKind::kObject,
                      FrameKind::kFlange, FrameKind::kBoard})
    if (name == FrameKindName(k)) return k;
  return std::nullopt;
}

}  // namespace cellcal
