/* Events (firmware -> host): numbered frames kept in a ring on the firmware so that the host, which
 * detects gaps in the numbering, can ask for them again (see cib/frame.h). */
#include "cib/frame.h"

/* ---- firmware side ------------------------------------------------------------------------ */

void cib_event_tx_init(struct cib_event_tx *tx) {
  tx->next_seq = 0;
  for (int i = 0; i < CIB_EVENT_RING; i++) tx->ring[i].valid = 0;
}

size_t cib_event_tx_send(struct cib_event_tx *tx, const uint8_t *payload, size_t len, uint8_t *out, size_t cap) {
  const uint16_t seq = tx->next_seq;
  const size_t n = cib_frame_encode(seq, CIB_FLAG_EVENT, payload, len, out, cap);
  if (n == 0 || n > CIB_EVENT_MAX_WIRE) return 0;
  /* The ring is indexed by seq: the slot of an event is overwritten CIB_EVENT_RING events later. */
  const unsigned slot = seq % CIB_EVENT_RING;
  tx->ring[slot].valid = 1;
  tx->ring[slot].seq = seq;
  tx->ring[slot].len = (uint8_t)n;
  for (size_t i = 0; i < n; i++) tx->ring[slot].wire[i] = out[i];
  tx->next_seq++;
  return n;
}

size_t cib_event_tx_resend(const struct cib_event_tx *tx, uint16_t seq, uint8_t *out, size_t cap) {
  const unsigned slot = seq % CIB_EVENT_RING;
  if (!tx->ring[slot].valid || tx->ring[slot].seq != seq) return 0;
  /* Decode the stored frame, set CIB_FLAG_RESENT, encode again (the CRC covers the flags). */
  uint8_t raw[CIB_FRAME_MAX_RAW];
  const size_t raw_len = cib_cobs_decode(tx->ring[slot].wire, (size_t)tx->ring[slot].len - 1, raw, sizeof raw);
  if (raw_len == (size_t)-1 || raw_len < CIB_FRAME_HEADER + CIB_FRAME_CRC) return 0;
  return cib_frame_encode(seq, (uint8_t)(raw[2] | CIB_FLAG_RESENT), raw + CIB_FRAME_HEADER,
                          raw_len - CIB_FRAME_HEADER - CIB_FRAME_CRC, out, cap);
}

/* ---- host side ---------------------------------------------------------------------------- */

void cib_event_rx_init(struct cib_event_rx *rx, int expect_zero) {
  /* Expecting seq 0 is the same as having seen seq 65535 and everything before it. */
  rx->synced = expect_zero ? 1 : 0;
  rx->highest = 0xFFFFu;
  rx->seen = ~(uint64_t)0;
  rx->delivered = rx->duplicates = rx->late = rx->gaps_opened = 0;
}

enum cib_event_rx_verdict cib_event_rx_accept(struct cib_event_rx *rx, uint16_t seq) {
  if (!rx->synced) {
    rx->synced = 1;
    rx->highest = seq;
    rx->seen = ~(uint64_t)0; /* nothing before the first event counts as missing */
    rx->delivered++;
    return CIB_EVENT_DELIVER;
  }
  const int32_t ahead = cib_seq_diff(rx->highest, seq);
  if (ahead > 0) {
    if (ahead > 1) rx->gaps_opened++;
    /* Shift the window: bit k stands for highest - k. */
    rx->seen = ahead >= 64 ? 0 : rx->seen << ahead;
    rx->seen |= 1;
    rx->highest = seq;
    rx->delivered++;
    return CIB_EVENT_DELIVER;
  }
  const int32_t back = -ahead; /* 0 = the highest itself */
  if (back >= CIB_EVENT_WINDOW || (rx->seen >> back & 1u)) {
    rx->duplicates++;
    return CIB_EVENT_DUPLICATE;
  }
  rx->seen |= (uint64_t)1 << back; /* a late event fills its gap */
  rx->late++;
  rx->delivered++;
  return CIB_EVENT_DELIVER;
}

int cib_event_rx_missing(const struct cib_event_rx *rx, uint16_t *first, uint16_t *last) {
  if (!rx->synced) return 0;
  /* Scan from the oldest bit towards the newest for the first run of zeros. The newest (k = 0) can be
   * missing too, after cib_event_rx_note_sent. */
  for (int k = CIB_EVENT_WINDOW - 1; k >= 0; k--) {
    if (rx->seen >> k & 1u) continue;
    int end = k;
    while (end - 1 >= 0 && !(rx->seen >> (end - 1) & 1u)) end--;
    *first = (uint16_t)(rx->highest - k);
    *last = (uint16_t)(rx->highest - end);
    return 1;
  }
  return 0;
}

void cib_event_rx_forget_before(struct cib_event_rx *rx, uint16_t seq) {
  const int32_t back = cib_seq_diff(seq, rx->highest); /* events older than seq are >= back+1 behind */
  if (back < 0) {
    /* seq is after everything seen: treat everything up to seq - 1 as done. */
    rx->highest = (uint16_t)(seq - 1);
    rx->seen = ~(uint64_t)0;
    return;
  }
  for (int k = back + 1; k < CIB_EVENT_WINDOW; k++) rx->seen |= (uint64_t)1 << k;
}

void cib_event_rx_note_sent(struct cib_event_rx *rx, uint16_t next_seq) {
  if (!rx->synced) {
    /* Joined a running firmware and no event seen yet: what it sent before is not ours, what it
     * sends from next_seq on is (the first event lost would otherwise never be noticed). */
    rx->synced = 1;
    rx->highest = (uint16_t)(next_seq - 1);
    rx->seen = ~(uint64_t)0;
    return;
  }
  const uint16_t last_sent = (uint16_t)(next_seq - 1);
  const int32_t ahead = cib_seq_diff(rx->highest, last_sent);
  if (ahead <= 0) return;
  /* Move the window to the last event sent, leaving the ones not seen as missing. */
  rx->seen = ahead >= 64 ? 0 : rx->seen << ahead;
  rx->highest = last_sent;
  rx->gaps_opened++;
}
