#include "link_messages.h"

extern "C" {
#include "cib_link_types.h"  // CIB_LINK_TYPES, CIB_N_LINK_TYPES
}

namespace cib::link {

const std::vector<LinkType>& HostLinkTypes() {
  static const std::vector<LinkType> types = {
#define CIB_X(t) LinkType{#t, ::cib::t::getHash()},
      CIB_LINK_TYPES(CIB_X)
#undef CIB_X
  };
  static_assert(CIB_N_LINK_TYPES <= 32, "identify_reply.type_fingerprints holds 32 entries");
  return types;
}

const char* LinkTypeName(int64_t fingerprint) {
  for (const LinkType& t : HostLinkTypes())
    if (t.fingerprint == fingerprint) return t.name;
  return nullptr;
}

std::vector<std::string> DifferingLinkTypes(const int64_t* fw, int n_fw) {
  std::vector<std::string> out;
  const auto& host = HostLinkTypes();
  const int n_host = static_cast<int>(host.size());
  for (int i = 0; i < n_host; ++i) {
    if (i >= n_fw)
      out.push_back(std::string(host[static_cast<size_t>(i)].name) + " (missing in the firmware)");
    else if (fw[i] != host[static_cast<size_t>(i)].fingerprint)
      out.push_back(host[static_cast<size_t>(i)].name);
  }
  for (int i = n_host; i < n_fw; ++i) out.push_back("#" + std::to_string(i) + " (unknown to the host)");
  return out;
}

}  // namespace cib::link
