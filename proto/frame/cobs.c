/* Consistent Overhead Byte Stuffing (Cheshire and Baker, 1999).
 *
 * The encoded form has no zero bytes: the data is cut at every zero, and each piece is preceded by a
 * code byte giving its length + 1 (a code of 0xFF means 254 data bytes with no zero after them).
 * The worst-case overhead is one byte per 254, plus one. */
#include "cib/frame.h"

size_t cib_cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t cap) {
  if (cap == 0) return 0;
  size_t code_at = 0; /* where the current code byte goes */
  size_t o = 1;       /* next output position */
  uint8_t code = 1;   /* length of the current piece + 1 */
  for (size_t i = 0; i < len; i++) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
      if (o > cap) return 0;
      continue;
    }
    if (o >= cap) return 0;
    out[o++] = in[i];
    if (++code == 0xFF) {
      /* A full piece of 254 bytes: close it without an implied zero. */
      out[code_at] = code;
      code = 1;
      if (i + 1 < len) {
        code_at = o++;
        if (o > cap) return 0;
      } else {
        return o; /* the data ended exactly at a full piece */
      }
    }
  }
  out[code_at] = code;
  return o;
}

size_t cib_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap) {
  size_t i = 0, o = 0;
  while (i < len) {
    const uint8_t code = in[i++];
    if (code == 0) return (size_t)-1;
    const size_t n = (size_t)code - 1;
    if (i + n > len) return (size_t)-1; /* the piece runs past the end */
    if (o + n > cap) return (size_t)-1;
    for (size_t k = 0; k < n; k++) {
      if (in[i] == 0) return (size_t)-1;
      out[o++] = in[i++];
    }
    /* A zero follows each piece but the last, and none follows a full (0xFF) piece. */
    if (code != 0xFF && i < len) {
      if (o >= cap) return (size_t)-1;
      out[o++] = 0;
    }
  }
  return o;
}
