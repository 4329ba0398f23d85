// The C++ types of every link message (generated from proto/*.lcm into the build folder), and the
// host's table of their fingerprints in the order of proto/link_types.txt, which the handshake
// compares with identify_reply.type_fingerprints.
//
// A type appended to link_types.txt needs its #include here: the X-macro table below then fails to
// compile until it is added, so the list cannot silently fall behind.
#ifndef CIB_LINK_LINK_MESSAGES_H
#define CIB_LINK_LINK_MESSAGES_H

#include <cstdint>
#include <string>
#include <vector>

#include "cib/ack.hpp"
#include "cib/block_event.hpp"
#include "cib/clear_fault.hpp"
#include "cib/configure.hpp"
#include "cib/controlled_stop.hpp"
#include "cib/emergency_stop.hpp"
#include "cib/exposure_done.hpp"
#include "cib/fault_event.hpp"
#include "cib/heartbeat.hpp"
#include "cib/home.hpp"
#include "cib/homing_result.hpp"
#include "cib/identify_reply.hpp"
#include "cib/identify_request.hpp"
#include "cib/move.hpp"
#include "cib/ping.hpp"
#include "cib/pong.hpp"
#include "cib/program_control.hpp"
#include "cib/resend_request.hpp"
#include "cib/run_block.hpp"
#include "cib/shoot.hpp"
#include "cib/status.hpp"
#include "cib/trigger_event.hpp"

namespace cib::link {

struct LinkType {
  const char* name;     // LCM type name without the package ("status")
  int64_t fingerprint;  // LCM type hash, the first 8 bytes of every encoded message
};

// The link types in the order of proto/link_types.txt (CIB_LINK_TYPES).
const std::vector<LinkType>& HostLinkTypes();

// Name of the link type with this fingerprint, or nullptr if it is not a link type.
const char* LinkTypeName(int64_t fingerprint);

// Names of the types whose fingerprints differ between the host's table and the firmware's
// (fw[0 .. n_fw-1], in link_types.txt order); a type the firmware lacks is named "<type> (missing
// in the firmware)", an extra firmware entry "#<index> (unknown to the host)". Empty if they agree.
std::vector<std::string> DifferingLinkTypes(const int64_t* fw, int n_fw);

// Encodes an LCM message (fingerprint first), the payload of a frame.
template <typename T>
std::vector<uint8_t> Encode(const T& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

}  // namespace cib::link

#endif
