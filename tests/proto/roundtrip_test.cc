// Every link message type encoded by the firmware's C code and by the host's C++ code gives the
// same bytes, and each side decodes what the other encoded. The list of types comes from
// proto/link_types.txt (CIB_LINK_TYPES), so a new type is tested without touching this file.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

extern "C" {
#include "cib_link_types.h"
}

// C headers of the link types.
extern "C" {
#include "cib_ack.h"
#include "cib_block_event.h"
#include "cib_clear_fault.h"
#include "cib_configure.h"
#include "cib_controlled_stop.h"
#include "cib_emergency_stop.h"
#include "cib_exposure_done.h"
#include "cib_fault_event.h"
#include "cib_heartbeat.h"
#include "cib_home.h"
#include "cib_homing_result.h"
#include "cib_identify_reply.h"
#include "cib_identify_request.h"
#include "cib_move.h"
#include "cib_ping.h"
#include "cib_pong.h"
#include "cib_program_control.h"
#include "cib_resend_request.h"
#include "cib_run_block.h"
#include "cib_shoot.h"
#include "cib_status.h"
#include "cib_trigger_event.h"
}
// C++ headers of every type.
#include "cib/ack.hpp"
#include "cib/block_event.hpp"
#include "cib/block_solution.hpp"
#include "cib/clear_fault.hpp"
#include "cib/configure.hpp"
#include "cib/controlled_stop.hpp"
#include "cib/emergency_stop.hpp"
#include "cib/exposure_done.hpp"
#include "cib/fault_event.hpp"
#include "cib/frame_meta.hpp"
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
#include "cib/session_state.hpp"
#include "cib/shoot.hpp"
#include "cib/status.hpp"
#include "cib/trigger_event.hpp"

extern "C" {
#include "cib/frame.h"
}

namespace {

using Bytes = std::vector<uint8_t>;

struct TypeResult {
  std::string name;
  int size_c = 0, size_cpp = 0;
  bool fixed_size = true;
  bool identical = true;
  bool fits_frame = true;
  int64_t hash_c = 0, hash_cpp = 0;
};

// Random field values: decode random bytes after the fingerprint (every bit pattern is a valid
// value for fixed-size integer and float fields), then check that both languages re-encode them
// to the very same bytes and decode each other's output.
template <typename CType, typename CppType>
TypeResult Check(const char* name, int (*c_encode)(void*, int, int, const CType*),
                 int (*c_decode)(const void*, int, int, CType*), int (*c_size)(const CType*),
                 int64_t (*c_hash)(void), std::mt19937& rng) {
  TypeResult r;
  r.name = name;
  CType zero{};
  r.size_c = c_size(&zero);
  CppType zero_cpp{};
  r.size_cpp = zero_cpp.getEncodedSize();
  r.hash_c = c_hash();
  r.hash_cpp = CppType::getHash();
  r.fits_frame = r.size_c <= CIB_FRAME_MAX_PAYLOAD;
  for (int trial = 0; trial < 50; ++trial) {
    Bytes input(static_cast<size_t>(r.size_c));
    for (auto& b : input) b = static_cast<uint8_t>(rng());
    const uint64_t h = static_cast<uint64_t>(r.hash_c);
    for (int i = 0; i < 8; ++i) input[static_cast<size_t>(i)] = static_cast<uint8_t>(h >> (56 - 8 * i));
    CType c{};
    if (c_decode(input.data(), 0, static_cast<int>(input.size()), &c) != r.size_c) r.identical = false;
    if (c_size(&c) != r.size_c) r.fixed_size = false;
    Bytes from_c(input.size());
    c_encode(from_c.data(), 0, static_cast<int>(from_c.size()), &c);
    CppType cpp{};
    if (cpp.decode(from_c.data(), 0, static_cast<int>(from_c.size())) != r.size_c) r.identical = false;
    Bytes from_cpp(input.size());
    cpp.encode(from_cpp.data(), 0, static_cast<int>(from_cpp.size()));
    CType back{};
    if (c_decode(from_cpp.data(), 0, static_cast<int>(from_cpp.size()), &back) != r.size_c) r.identical = false;
    Bytes again(input.size());
    c_encode(again.data(), 0, static_cast<int>(again.size()), &back);
    // Floats with NaN payloads could in principle be canonicalised; the link types have no floats.
    if (from_c != input || from_cpp != input || again != input) r.identical = false;
  }
  return r;
}

std::vector<TypeResult> CheckAll() {
  std::mt19937 rng(42);
  std::vector<TypeResult> results;
#define X(t)                                                                                          \
  results.push_back(Check<cib_##t, cib::t>(#t, cib_##t##_encode, cib_##t##_decode, cib_##t##_encoded_size, \
                                           __cib_##t##_get_hash, rng));
  CIB_LINK_TYPES(X)
#undef X
  return results;
}

TEST(RoundTrip, EveryLinkTypeIsByteIdenticalBetweenCAndCpp) {
  const auto results = CheckAll();
  ASSERT_EQ(static_cast<int>(results.size()), CIB_N_LINK_TYPES);
  for (const auto& r : results) {
    EXPECT_EQ(r.size_c, r.size_cpp) << r.name;
    EXPECT_EQ(r.hash_c, r.hash_cpp) << r.name << ": C and C++ fingerprints differ";
    EXPECT_TRUE(r.identical) << r.name << ": encodings differ";
    EXPECT_TRUE(r.fixed_size) << r.name << ": link types must have fixed-size fields only";
    EXPECT_TRUE(r.fits_frame) << r.name << ": " << r.size_c << " bytes exceed CIB_FRAME_MAX_PAYLOAD";
  }
}

TEST(RoundTrip, FingerprintsOfTheLinkTypesAreDistinct) {
  const auto results = CheckAll();
  for (size_t i = 0; i < results.size(); ++i)
    for (size_t j = i + 1; j < results.size(); ++j)
      EXPECT_NE(results[i].hash_c, results[j].hash_c) << results[i].name << " vs " << results[j].name;
}

TEST(RoundTrip, IdentifyReplyHoldsAFingerprintForEveryLinkType) {
  cib_identify_reply reply{};
  EXPECT_GE(static_cast<int>(sizeof reply.type_fingerprints / sizeof reply.type_fingerprints[0]), CIB_N_LINK_TYPES);
}

TEST(RoundTrip, FieldsSurviveCToCppThroughAFrame) {
  cib_trigger_event e{};
  e.mcu_time_us = 123456789012345LL;
  e.block = 1;
  e.stop = 29;
  e.attempt = 2;
  e.result = 106;
  e.position = -288000;
  e.t_trigger_us = 1000001;
  e.t_exposure_start_us = 1052003;
  e.t_exposure_end_us = 1060003;
  uint8_t payload[CIB_FRAME_MAX_PAYLOAD];
  const int n = cib_trigger_event_encode(payload, 0, sizeof payload, &e);
  ASSERT_GT(n, 0);
  uint8_t wire[CIB_FRAME_MAX_WIRE];
  const size_t w = cib_frame_encode(17, CIB_FLAG_EVENT, payload, static_cast<size_t>(n), wire, sizeof wire);
  cib_deframer d;
  cib_deframer_init(&d);
  cib_frame f{};
  int got = 0;
  for (size_t i = 0; i < w; ++i) got += cib_deframer_push(&d, wire[i], &f);
  ASSERT_EQ(got, 1);
  EXPECT_EQ(cib_frame_fingerprint(&f), cib::trigger_event::getHash());
  cib::trigger_event cpp{};  // LCM types leave numbers uninitialised: value-initialise
  ASSERT_EQ(cpp.decode(f.payload, 0, f.len), n);
  EXPECT_EQ(cpp.mcu_time_us, e.mcu_time_us);
  EXPECT_EQ(cpp.block, 1);
  EXPECT_EQ(cpp.stop, 29);
  EXPECT_EQ(cpp.attempt, 2);
  EXPECT_EQ(cpp.result, 106);
  EXPECT_EQ(cpp.position, -288000);
  EXPECT_EQ(cpp.t_exposure_start_us, 1052003);
  EXPECT_EQ(cpp.t_exposure_end_us, 1060003);
}

TEST(RoundTrip, MalformedMessagesAreRefusedByBothDecoders) {
  cib_status s{};
  uint8_t buf[256];
  const int n = cib_status_encode(buf, 0, sizeof buf, &s);
  ASSERT_GT(n, 0);
  // Truncated.
  cib_status c{};
  EXPECT_LT(cib_status_decode(buf, 0, n - 1, &c), 0);
  cib::status cpp{};  // LCM types leave numbers uninitialised: value-initialise
  EXPECT_LT(cpp.decode(buf, 0, n - 1), 0);
  // Wrong fingerprint (another type's bytes).
  buf[3] ^= 0x40;
  EXPECT_LT(cib_status_decode(buf, 0, n, &c), 0);
  EXPECT_LT(cpp.decode(buf, 0, n), 0);
}

TEST(RoundTrip, BusTypesRoundTripInCpp) {
  cib::frame_meta m{};  // LCM types leave numbers uninitialised: value-initialise
  m.utime = 1765680000000000LL;
  m.session = "2026-12-14T03-00-00";
  m.image_id = "II-07";
  m.block = 1;
  m.stop = 7;
  m.attempt = 0;
  m.position = 67200;
  m.alpha_deg = 84.0;
  m.alpha_sigma_deg = 0.00125;
  m.t_exposure_host_us = 1765680000123456LL;
  m.path = "frames/II-07.png";
  m.width = 1280;
  m.height = 1024;
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  ASSERT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  cib::frame_meta back{};  // LCM types leave numbers uninitialised: value-initialise
  ASSERT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(back.image_id, "II-07");
  EXPECT_EQ(back.path, "frames/II-07.png");
  EXPECT_DOUBLE_EQ(back.alpha_deg, 84.0);

  cib::block_solution s{};  // LCM types leave numbers uninitialised: value-initialise
  s.session = "x";
  s.blocks = "I+II";
  s.sigma0 = 0.23;
  s.result_path = "results/I+II.json";
  buf.resize(static_cast<size_t>(s.getEncodedSize()));
  s.encode(buf.data(), 0, static_cast<int>(buf.size()));
  cib::block_solution sb{};  // LCM types leave numbers uninitialised: value-initialise
  ASSERT_GT(sb.decode(buf.data(), 0, static_cast<int>(buf.size())), 0);
  EXPECT_EQ(sb.blocks, "I+II");
  EXPECT_DOUBLE_EQ(sb.sigma0, 0.23);

  cib::session_state st{};  // LCM types leave numbers uninitialised: value-initialise
  st.session = "x";
  st.state = "block";
  st.message = "stop 3 re-shot";
  buf.resize(static_cast<size_t>(st.getEncodedSize()));
  st.encode(buf.data(), 0, static_cast<int>(buf.size()));
  cib::session_state stb{};  // LCM types leave numbers uninitialised: value-initialise
  ASSERT_GT(stb.decode(buf.data(), 0, static_cast<int>(buf.size())), 0);
  EXPECT_EQ(stb.message, "stop 3 re-shot");
}

}  // namespace
