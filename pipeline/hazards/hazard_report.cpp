#include "pipeline/hazards/hazard_report.h"

namespace stepguard {

std::string_view to_string(DropOffState state) {
  switch (state) {
    case DropOffState::kUnknown:
      return "unknown";
    case DropOffState::kSafe:
      return "safe";
    case DropOffState::kWarning:
      return "warning";
    case DropOffState::kDanger:
      return "danger";
  }
  return "unknown";
}

std::string_view to_string(Side side) {
  switch (side) {
    case Side::kNone:
      return "none";
    case Side::kLeft:
      return "left";
    case Side::kCentre:
      return "centre";
    case Side::kRight:
      return "right";
  }
  return "none";
}

}  // namespace stepguard
