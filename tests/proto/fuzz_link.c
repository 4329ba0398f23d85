/* libFuzzer harness: arbitrary bytes from the serial line through the firmware's receive path —
 * deframer, fingerprint dispatch to the C decoder of every link type, the reliable-command
 * receiver — and the host's event receiver. Run under ASan and UBSan (preset "asan").
 * Any crash, leak, overflow or undefined behaviour is a finding.
 *
 * Random bytes almost never carry a valid CRC-32, so half of the inputs (first byte odd) are first
 * turned into well-formed frames: the input is cut into chunks [type, seq, flags, len, body...],
 * each framed with the fingerprint of link type `type` and a correct CRC, so that the decoders of
 * every message type see arbitrary, truncated and oversized bodies. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "cib/codes.h"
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

/* One handler per link type: decode with the generated C code and re-encode. */
#define X(t)                                                                        \
  static int handle_##t(void *ctx, const struct cib_frame *f) {                     \
    (void)ctx;                                                                      \
    cib_##t msg;                                                                    \
    memset(&msg, 0, sizeof msg);                                                    \
    if (cib_##t##_decode(f->payload, 0, f->len, &msg) < 0) return CIB_ERR_DECODE;  \
    uint8_t out[CIB_FRAME_MAX_PAYLOAD];                                             \
    if (cib_##t##_encode(out, 0, sizeof out, &msg) < 0) return CIB_ERR_DECODE;     \
    return CIB_OK;                                                                  \
  }
CIB_LINK_TYPES(X)
#undef X

static struct cib_dispatch_entry table[CIB_N_LINK_TYPES];

/* Turn the input into valid frames (see above). Returns the number of wire bytes written. */
static size_t make_frames(const uint8_t *data, size_t size, uint8_t *wire, size_t cap) {
  size_t i = 1, w = 0;
  while (i + 4 <= size) {
    const uint8_t type = data[i], flags = data[i + 2], len = data[i + 3];
    const uint16_t seq = data[i + 1];
    i += 4;
    uint8_t payload[CIB_FRAME_MAX_PAYLOAD];
    const uint64_t fp = (uint64_t)table[type % CIB_N_LINK_TYPES].fingerprint;
    for (int k = 0; k < 8; k++) payload[k] = (uint8_t)(fp >> (56 - 8 * k));
    size_t n = 8;
    for (size_t k = 0; k < len && i < size && n < sizeof payload; k++) payload[n++] = data[i++];
    if (w + CIB_FRAME_MAX_WIRE > cap) break;
    w += cib_frame_encode(seq, flags, payload, n, wire + w, cap - w);
  }
  return w;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static int ready = 0;
  if (!ready) {
    size_t i = 0;
#define X(t) table[i].fingerprint = __cib_##t##_get_hash(), table[i].handler = handle_##t, i++;
    CIB_LINK_TYPES(X)
#undef X
    ready = 1;
  }
  struct cib_deframer d;
  struct cib_rel_rx rx;
  struct cib_event_rx events;
  cib_deframer_init(&d);
  cib_rel_rx_init(&rx);
  cib_event_rx_init(&events, size > 0 && (data[0] & 1));
  static uint8_t framed[64 * CIB_FRAME_MAX_WIRE];
  if (size > 0 && (data[0] & 1)) {
    size = make_frames(data, size, framed, sizeof framed);
    data = framed;
  }
  struct cib_frame f;
  for (size_t i = 0; i < size; i++) {
    if (!cib_deframer_push(&d, data[i], &f)) continue;
    if (f.flags & CIB_FLAG_RELIABLE) {
      if (cib_rel_rx_check(&rx, f.seq, f.flags) == CIB_RX_EXECUTE) {
        cib_dispatch(table, CIB_N_LINK_TYPES, NULL, &f);
        cib_rel_rx_store_ack(&rx, f.seq, f.payload, f.len);
      } else {
        size_t len;
        (void)cib_rel_rx_stored_ack(&rx, f.seq, &len);
      }
    } else {
      cib_dispatch(table, CIB_N_LINK_TYPES, NULL, &f);
    }
    if (f.flags & CIB_FLAG_EVENT) {
      cib_event_rx_accept(&events, f.seq);
      uint16_t a, b;
      if (cib_event_rx_missing(&events, &a, &b)) cib_event_rx_forget_before(&events, f.seq);
      cib_event_rx_note_sent(&events, (uint16_t)(f.seq + (f.len & 7)));
    }
  }
  return 0;
}
