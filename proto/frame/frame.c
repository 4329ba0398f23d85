/* Frames: [seq LE16][flags][payload][CRC-32 LE], COBS-encoded, 0x00-terminated (see cib/frame.h). */
#include "cib/frame.h"

#include "cib/codes.h" /* CIB_ERR_UNKNOWN_TYPE */

static void put_le32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
  p[2] = (uint8_t)(v >> 16);
  p[3] = (uint8_t)(v >> 24);
}

static uint32_t get_le32(const uint8_t *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

size_t cib_frame_encode(uint16_t seq, uint8_t flags, const uint8_t *payload, size_t len, uint8_t *out, size_t cap) {
  if (len == 0 || len > CIB_FRAME_MAX_PAYLOAD || payload == NULL) return 0;
  uint8_t raw[CIB_FRAME_MAX_RAW];
  raw[0] = (uint8_t)seq;
  raw[1] = (uint8_t)(seq >> 8);
  raw[2] = flags;
  for (size_t i = 0; i < len; i++) raw[CIB_FRAME_HEADER + i] = payload[i];
  const size_t body = CIB_FRAME_HEADER + len;
  put_le32(raw + body, cib_crc32(raw, body));
  if (cap < 1) return 0;
  const size_t n = cib_cobs_encode(raw, body + CIB_FRAME_CRC, out, cap - 1);
  if (n == 0) return 0;
  out[n] = 0x00;
  return n + 1;
}

int64_t cib_frame_fingerprint(const struct cib_frame *frame) {
  if (frame->len < CIB_FINGERPRINT_SIZE) return 0;
  uint64_t v = 0;
  for (int i = 0; i < CIB_FINGERPRINT_SIZE; i++) v = v << 8 | frame->payload[i]; /* LCM: big-endian */
  return (int64_t)v;
}

void cib_deframer_init(struct cib_deframer *d) {
  d->n = 0;
  d->overflow = 0;
  d->stats.frames_ok = 0;
  d->stats.crc_errors = 0;
  d->stats.cobs_errors = 0;
  d->stats.too_long = 0;
  d->stats.too_short = 0;
  d->stats.bytes_discarded = 0;
}

/* A delimiter arrived: decode and check the body collected so far. */
static int finish_frame(struct cib_deframer *d, struct cib_frame *out) {
  const uint16_t n = d->n;
  d->n = 0;
  if (d->overflow) {
    d->overflow = 0;
    d->stats.too_long++;
    d->stats.bytes_discarded += n;
    return 0;
  }
  if (n == 0) return 0; /* back-to-back delimiters: idle line, not an error */
  const size_t raw_len = cib_cobs_decode(d->body, n, d->raw, sizeof d->raw);
  if (raw_len == (size_t)-1) {
    d->stats.cobs_errors++;
    d->stats.bytes_discarded += n;
    return 0;
  }
  if (raw_len < CIB_FRAME_HEADER + CIB_FINGERPRINT_SIZE + CIB_FRAME_CRC) {
    d->stats.too_short++;
    d->stats.bytes_discarded += n;
    return 0;
  }
  const size_t body = raw_len - CIB_FRAME_CRC;
  if (cib_crc32(d->raw, body) != get_le32(d->raw + body)) {
    d->stats.crc_errors++;
    d->stats.bytes_discarded += n;
    return 0;
  }
  out->seq = (uint16_t)(d->raw[0] | d->raw[1] << 8);
  out->flags = d->raw[2];
  out->payload = d->raw + CIB_FRAME_HEADER;
  out->len = (uint16_t)(body - CIB_FRAME_HEADER);
  d->stats.frames_ok++;
  return 1;
}

int cib_deframer_push(struct cib_deframer *d, uint8_t byte, struct cib_frame *out) {
  if (byte == 0x00) return finish_frame(d, out);
  if (d->overflow) {
    d->n = d->n < UINT16_MAX ? d->n + 1 : d->n; /* count what is discarded, saturating */
    return 0;
  }
  if (d->n >= sizeof d->body) {
    d->overflow = 1; /* keep discarding until the next delimiter */
    d->n++;
    return 0;
  }
  d->body[d->n++] = byte;
  return 0;
}

int cib_dispatch(const struct cib_dispatch_entry *table, size_t n, void *ctx, const struct cib_frame *frame) {
  const int64_t fp = cib_frame_fingerprint(frame);
  for (size_t i = 0; i < n; i++)
    if (table[i].fingerprint == fp && table[i].handler != NULL) return table[i].handler(ctx, frame);
  return CIB_ERR_UNKNOWN_TYPE;
}

int32_t cib_seq_diff(uint16_t a, uint16_t b) { return (int32_t)(int16_t)(uint16_t)(b - a); }
