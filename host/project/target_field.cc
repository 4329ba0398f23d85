#include "project/target_field.h"

namespace cib::project {

const char* TargetKindName(TargetKind kind) {
  switch (kind) {
    case TargetKind::kCoded: return "coded";
    case TargetKind::kUncoded: return "uncoded";
    case TargetKind::kRetro: return "retro";
  }
  return "?";
}

bool TargetKindFromName(const std::string& name, TargetKind* kind) {
  for (TargetKind k : {TargetKind::kCoded, TargetKind::kUncoded, TargetKind::kRetro})
    if (name == TargetKindName(k)) {
      *kind = k;
      return true;
    }
  return false;
}

}  // namespace cib::project
