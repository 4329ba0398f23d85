/* Reliable host -> firmware commands: a sliding window with acks on the host, exactly-once in-order
 * execution with stored acks on the firmware (see cib/frame.h). */
#include "cib/frame.h"

#include "cib/codes.h" /* CIB_OK, CIB_ERR_QUEUE_FULL, CIB_ERR_BAD_ARGUMENT */

/* ---- host side ---------------------------------------------------------------------------- */

static uint32_t clamp_rto(uint32_t rto) {
  if (rto < CIB_RTO_MIN_US) return CIB_RTO_MIN_US;
  if (rto > CIB_RTO_MAX_US) return CIB_RTO_MAX_US;
  return rto;
}

void cib_rel_tx_init(struct cib_rel_tx *tx, uint16_t first_seq, uint32_t initial_rto_us, uint8_t max_tries) {
  tx->next_seq = first_seq;
  tx->synced = 0;
  tx->max_tries = max_tries ? max_tries : 1;
  tx->srtt_us = 0;
  tx->rttvar_us = 0;
  tx->rto_us = clamp_rto(initial_rto_us);
  tx->have_rtt = 0;
  for (int i = 0; i < CIB_TX_WINDOW; i++) tx->slots[i].used = 0;
  tx->stats.sent = tx->stats.acked = tx->stats.retransmits = tx->stats.gave_up = tx->stats.stray_acks = 0;
}

/* Frame bytes of a slot, with the flags it must carry now. */
static int frame_slot(struct cib_rel_tx_slot *s, uint8_t flags, const uint8_t *payload, size_t len) {
  const size_t n = cib_frame_encode(s->seq, flags, payload, len, s->wire, sizeof s->wire);
  s->wire_len = (uint16_t)n;
  return n != 0;
}

int cib_rel_tx_resync(struct cib_rel_tx *tx, uint16_t *dropped, int max) {
  int n = 0;
  for (int i = 0; i < CIB_TX_WINDOW; i++) {
    struct cib_rel_tx_slot *s = &tx->slots[i];
    if (!s->used) continue;
    if (n < max && dropped != NULL) dropped[n] = s->seq;
    n++;
    s->used = 0;
  }
  tx->synced = 0;
  return n;
}

int cib_rel_tx_in_flight(const struct cib_rel_tx *tx) {
  int n = 0;
  for (int i = 0; i < CIB_TX_WINDOW; i++) n += tx->slots[i].used;
  return n;
}

int cib_rel_tx_send(struct cib_rel_tx *tx, const uint8_t *payload, size_t len, uint64_t now_us,
                    uint16_t *seq, const uint8_t **wire, size_t *wire_len) {
  if (len == 0 || len > CIB_FRAME_MAX_PAYLOAD || payload == NULL) return CIB_ERR_BAD_ARGUMENT;
  /* Until the receiver has confirmed the base (first ack), one command at a time: a lost SYNC frame
   * must not let a later seq become the base. */
  const int window = tx->synced ? CIB_TX_WINDOW : 1;
  if (cib_rel_tx_in_flight(tx) >= window) return CIB_ERR_QUEUE_FULL;
  /* The window is contiguous: nothing beyond the oldest unacknowledged command + window, so the
   * receiver is never further ahead of a command whose ack was lost than its ack history reaches. */
  for (int i = 0; i < CIB_TX_WINDOW; i++)
    if (tx->slots[i].used && cib_seq_diff(tx->slots[i].seq, tx->next_seq) >= window) return CIB_ERR_QUEUE_FULL;
  struct cib_rel_tx_slot *s = NULL;
  for (int i = 0; i < CIB_TX_WINDOW; i++)
    if (!tx->slots[i].used) {
      s = &tx->slots[i];
      break;
    }
  if (s == NULL) return CIB_ERR_QUEUE_FULL;
  s->seq = tx->next_seq;
  const uint8_t flags = (uint8_t)(CIB_FLAG_RELIABLE | (tx->synced ? 0 : CIB_FLAG_SYNC));
  if (!frame_slot(s, flags, payload, len)) return CIB_ERR_BAD_ARGUMENT;
  s->used = 1;
  s->tries = 1;
  s->sent_us = now_us;
  s->deadline_us = now_us + tx->rto_us;
  tx->next_seq++;
  tx->stats.sent++;
  *seq = s->seq;
  *wire = s->wire;
  *wire_len = s->wire_len;
  return CIB_OK;
}

/* RFC 6298, in microseconds with integer arithmetic: alpha = 1/8, beta = 1/4. */
static void rtt_sample(struct cib_rel_tx *tx, uint32_t rtt) {
  if (!tx->have_rtt) {
    tx->srtt_us = rtt;
    tx->rttvar_us = rtt / 2;
    tx->have_rtt = 1;
  } else {
    const uint32_t err = rtt > tx->srtt_us ? rtt - tx->srtt_us : tx->srtt_us - rtt;
    tx->rttvar_us = tx->rttvar_us - tx->rttvar_us / 4 + err / 4;
    tx->srtt_us = tx->srtt_us - tx->srtt_us / 8 + rtt / 8;
  }
  tx->rto_us = clamp_rto(tx->srtt_us + 4 * tx->rttvar_us);
}

int cib_rel_tx_on_ack(struct cib_rel_tx *tx, uint16_t seq, uint64_t now_us) {
  for (int i = 0; i < CIB_TX_WINDOW; i++) {
    struct cib_rel_tx_slot *s = &tx->slots[i];
    if (!s->used || s->seq != seq) continue;
    if (s->tries == 1) { /* Karn: a retransmitted command gives an ambiguous round trip */
      const uint64_t rtt = now_us > s->sent_us ? now_us - s->sent_us : 0;
      rtt_sample(tx, rtt > CIB_RTO_MAX_US ? CIB_RTO_MAX_US : (uint32_t)rtt);
    }
    s->used = 0;
    tx->synced = 1;
    tx->stats.acked++;
    return 1;
  }
  tx->stats.stray_acks++;
  return 0;
}

int cib_rel_tx_poll(struct cib_rel_tx *tx, uint64_t now_us, uint16_t *seq, const uint8_t **wire, size_t *wire_len) {
  /* Oldest due command first, so that the receiver, which executes in order, gets the one it waits for. */
  int due = -1;
  for (int i = 0; i < CIB_TX_WINDOW; i++) {
    const struct cib_rel_tx_slot *s = &tx->slots[i];
    if (!s->used || now_us < s->deadline_us) continue;
    if (due < 0 || cib_seq_diff(tx->slots[due].seq, s->seq) < 0) due = i;
  }
  if (due < 0) return 0;
  struct cib_rel_tx_slot *s = &tx->slots[due];
  *seq = s->seq;
  if (s->tries >= tx->max_tries) {
    s->used = 0;
    tx->stats.gave_up++;
    return -1;
  }
  s->tries++;
  s->sent_us = now_us;
  /* Exponential back-off: each retransmission waits twice as long as the one before. */
  uint32_t wait = tx->rto_us;
  for (int k = 1; k < s->tries && wait < CIB_RTO_MAX_US; k++) wait *= 2;
  s->deadline_us = now_us + clamp_rto(wait);
  /* Mark the retransmission in the frame: rewrite the flags byte inside the stored frame. */
  uint8_t raw[CIB_FRAME_MAX_RAW];
  const size_t raw_len = cib_cobs_decode(s->wire, (size_t)s->wire_len - 1, raw, sizeof raw);
  if (raw_len != (size_t)-1 && !(raw[2] & CIB_FLAG_RESENT))
    frame_slot(s, (uint8_t)(raw[2] | CIB_FLAG_RESENT), raw + CIB_FRAME_HEADER, raw_len - CIB_FRAME_HEADER - CIB_FRAME_CRC);
  tx->stats.retransmits++;
  *wire = s->wire;
  *wire_len = s->wire_len;
  return 1;
}

/* ---- firmware side ------------------------------------------------------------------------ */

void cib_rel_rx_init(struct cib_rel_rx *rx) {
  rx->synced = 0;
  rx->expected = 0;
  rx->next_slot = 0;
  for (int i = 0; i < CIB_RX_ACK_HISTORY; i++) rx->history[i].valid = 0;
  rx->duplicates = 0;
  rx->out_of_order = 0;
}

static int remembered(const struct cib_rel_rx *rx, uint16_t seq) {
  for (int i = 0; i < CIB_RX_ACK_HISTORY; i++)
    if (rx->history[i].valid && rx->history[i].seq == seq) return 1;
  return 0;
}

enum cib_rel_rx_verdict cib_rel_rx_check(struct cib_rel_rx *rx, uint16_t seq, uint8_t flags) {
  if (rx->synced && seq == rx->expected) {
    rx->expected++;
    return CIB_RX_EXECUTE;
  }
  const int32_t behind = rx->synced ? -cib_seq_diff(rx->expected, seq) : 0; /* 1 = the last executed */
  if (flags & CIB_FLAG_SYNC) {
    /* The sender sends SYNC frames one at a time until it sees an ack, so a SYNC duplicate can only
     * be the retransmission of the last command executed. Anything else starts a new sequence (the
     * host restarted, or this receiver was reset). */
    if (behind == 1 && remembered(rx, seq)) {
      rx->duplicates++;
      return CIB_RX_DUPLICATE;
    }
    rx->synced = 1;
    rx->expected = (uint16_t)(seq + 1);
    return CIB_RX_EXECUTE;
  }
  if (behind >= 1 && behind <= CIB_RX_ACK_HISTORY) {
    /* Executed already; its ack is normally still stored. */
    rx->duplicates++;
    return CIB_RX_DUPLICATE;
  }
  rx->out_of_order++;
  return CIB_RX_OUT_OF_ORDER;
}

void cib_rel_rx_store_ack(struct cib_rel_rx *rx, uint16_t seq, const uint8_t *ack, size_t len) {
  if (len > CIB_ACK_MAX) return;
  int slot = -1;
  for (int i = 0; i < CIB_RX_ACK_HISTORY; i++)
    if (rx->history[i].valid && rx->history[i].seq == seq) slot = i;
  if (slot < 0) {
    slot = rx->next_slot;
    rx->next_slot = (uint8_t)((rx->next_slot + 1) % CIB_RX_ACK_HISTORY);
  }
  rx->history[slot].valid = 1;
  rx->history[slot].seq = seq;
  rx->history[slot].len = (uint8_t)len;
  for (size_t i = 0; i < len; i++) rx->history[slot].ack[i] = ack[i];
}

const uint8_t *cib_rel_rx_stored_ack(const struct cib_rel_rx *rx, uint16_t seq, size_t *len) {
  for (int i = 0; i < CIB_RX_ACK_HISTORY; i++)
    if (rx->history[i].valid && rx->history[i].seq == seq) {
      *len = rx->history[i].len;
      return rx->history[i].ack;
    }
  return NULL;
}
