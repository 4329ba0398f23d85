// Link message costs: for every link type, payload bytes, wire bytes (frame header, CRC, COBS and
// delimiter) and overhead; and the time to encode+frame and to deframe+decode one message, measured
// over many repetitions in one run. Prints a Markdown table (docs/benchmarks.md).
//   bench_link [repetitions]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

extern "C" {
#include "cib/frame.h"
#include "cib_link_types.h"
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

namespace {

volatile uint64_t g_sink;  // keeps the optimiser from removing the measured work

template <typename T>
void Bench(const char* name, int (*encode)(void*, int, int, const T*), int (*decode)(const void*, int, int, T*),
           int (*size)(const T*), int reps) {
  T msg;
  std::memset(&msg, 0, sizeof msg);
  // Typical values: small non-zero numbers in every byte would be unusual; fill with a pattern
  // that has zeros (as real messages do) so COBS overhead is representative.
  unsigned char* raw = reinterpret_cast<unsigned char*>(&msg);
  for (size_t i = 0; i < sizeof msg; ++i) raw[i] = (i % 3 == 0) ? 0 : static_cast<unsigned char>(i * 37);
  uint8_t payload[CIB_FRAME_MAX_PAYLOAD];
  uint8_t wire[CIB_FRAME_MAX_WIRE];
  const int n = size(&msg);
  encode(payload, 0, sizeof payload, &msg);
  const size_t w = cib_frame_encode(1, 0, payload, static_cast<size_t>(n), wire, sizeof wire);

  auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) {
    raw[sizeof msg - 1] = static_cast<unsigned char>(r);
    encode(payload, 0, sizeof payload, &msg);
    g_sink += cib_frame_encode(static_cast<uint16_t>(r), 0, payload, static_cast<size_t>(n), wire, sizeof wire);
  }
  auto t1 = std::chrono::steady_clock::now();
  cib_deframer d;
  cib_deframer_init(&d);
  T out;
  cib_frame f;
  for (int r = 0; r < reps; ++r) {
    for (size_t i = 0; i < w; ++i)
      if (cib_deframer_push(&d, wire[i], &f)) g_sink += static_cast<uint64_t>(decode(f.payload, 0, f.len, &out));
  }
  auto t2 = std::chrono::steady_clock::now();
  const double enc_ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / reps;
  const double dec_ns = std::chrono::duration<double, std::nano>(t2 - t1).count() / reps;
  const int overhead = static_cast<int>(w) - n;
  std::printf("| %-17s | %7d | %5zu | %4d (%5.1f %%) | %9.0f | %9.0f | %8.1f |\n", name, n, w, overhead,
              100.0 * overhead / n, enc_ns, dec_ns, w * 10.0 / 115200.0 * 1000.0);
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 200000;
  std::printf("| message           | payload | wire  | overhead       | encode+frame ns | deframe+decode ns | ms at 115200 baud |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
#define X(t) Bench<cib_##t>(#t, cib_##t##_encode, cib_##t##_decode, cib_##t##_encoded_size, reps);
  CIB_LINK_TYPES(X)
#undef X
  return 0;
}
