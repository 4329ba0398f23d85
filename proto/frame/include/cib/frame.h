/* CIB link framing: one small C library compiled into the firmware and into the host.
 * No allocation, no OS calls, no floating point; every buffer is owned by the caller's structs.
 *
 * A frame on the wire is the COBS encoding of
 *     [seq: uint16 LE][flags: uint8][payload: LCM-encoded message, 8-byte fingerprint first][CRC-32 LE]
 * followed by one 0x00 delimiter. COBS removes every zero from the body, so the delimiter marks frame
 * boundaries without ambiguity and a receiver that lost bytes resynchronises at the next 0x00. The
 * CRC-32 (IEEE 802.3, reflected) covers seq, flags and payload. A frame whose CRC, COBS structure or
 * length is wrong is dropped and counted, never delivered.
 *
 * Two sequence spaces share the seq field, told apart by the flags:
 *  - reliable commands (host -> firmware, CIB_FLAG_RELIABLE): the firmware executes each seq exactly
 *    once and in order and answers with an ack message naming the seq (struct cib_rel_rx); the host
 *    keeps a window of unacknowledged commands and retransmits after a timeout that adapts to the
 *    measured round trip (struct cib_rel_tx);
 *  - events (firmware -> host, CIB_FLAG_EVENT): numbered by the firmware, kept in a small ring so that
 *    the host, which detects gaps (struct cib_event_rx), can ask for them again (struct cib_event_tx).
 * Frames with neither flag (status, pong, ping, heartbeat, identify) are fire-and-forget.
 */
#ifndef CIB_FRAME_H
#define CIB_FRAME_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* uint8_t ... */

#ifdef __cplusplus
extern "C" {
#endif

/* ---- sizes -------------------------------------------------------------------------------- */

#define CIB_FRAME_MAX_PAYLOAD 400 /* largest LCM message incl. its fingerprint (bytes) */
#define CIB_FRAME_HEADER 3        /* seq (2) + flags (1) */
#define CIB_FRAME_CRC 4           /* CRC-32 */
#define CIB_FRAME_MAX_RAW (CIB_FRAME_HEADER + CIB_FRAME_MAX_PAYLOAD + CIB_FRAME_CRC)
/* COBS adds one byte per 254 and one leading code byte; plus the 0x00 delimiter. */
#define CIB_FRAME_MAX_WIRE (CIB_FRAME_MAX_RAW + CIB_FRAME_MAX_RAW / 254 + 2)
#define CIB_FINGERPRINT_SIZE 8    /* LCM type hash at the start of every payload (big-endian) */

/* ---- flags -------------------------------------------------------------------------------- */

#define CIB_FLAG_RELIABLE 0x01 /* host -> firmware command: execute once, answer with an ack */
#define CIB_FLAG_EVENT 0x02    /* firmware -> host event numbered in the event sequence */
#define CIB_FLAG_RESENT 0x04   /* this frame is a retransmission (informative) */
#define CIB_FLAG_SYNC 0x08     /* reliable: the sender (re)starts its sequence at this seq */

/* ---- checksums and byte stuffing ---------------------------------------------------------- */

/* CRC-32 (IEEE, reflected, init and final xor 0xFFFFFFFF) of len bytes; crc32("123456789") = 0xCBF43926. */
uint32_t cib_crc32(const uint8_t *data, size_t len);

/* COBS-encode len bytes into out (no delimiter appended). Returns the encoded length, or 0 if cap is
 * too small. The encoded length is at most len + len / 254 + 1. */
size_t cib_cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t cap);

/* COBS-decode len bytes (no delimiter) into out. Returns the decoded length, or (size_t)-1 if the input
 * is not valid COBS (a zero byte, a code running past the end) or does not fit in cap. */
size_t cib_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap);

/* ---- frames ------------------------------------------------------------------------------- */

/* A decoded frame. payload points into the decoder's buffer: valid until its next call. */
struct cib_frame {
  uint16_t seq;
  uint8_t flags;
  uint16_t len;           /* payload length (bytes) */
  const uint8_t *payload; /* LCM message: fingerprint first */
};

/* Encode one frame into out: COBS body and the 0x00 delimiter. Returns the wire length, or 0 if the
 * payload is empty, longer than CIB_FRAME_MAX_PAYLOAD, or cap is smaller than the frame. */
size_t cib_frame_encode(uint16_t seq, uint8_t flags, const uint8_t *payload, size_t len, uint8_t *out, size_t cap);

/* The LCM fingerprint at the start of a payload (0 if the payload is shorter than 8 bytes). */
int64_t cib_frame_fingerprint(const struct cib_frame *frame);

/* Counters of a stream decoder: what arrived and what was dropped, and why. */
struct cib_frame_stats {
  uint32_t frames_ok;       /* frames delivered */
  uint32_t crc_errors;      /* COBS-valid frames whose CRC did not match */
  uint32_t cobs_errors;     /* bodies that were not valid COBS */
  uint32_t too_long;        /* bodies longer than CIB_FRAME_MAX_WIRE (discarded up to the next 0x00) */
  uint32_t too_short;       /* bodies too short to hold header, fingerprint and CRC */
  uint32_t bytes_discarded; /* bytes that were part of a dropped frame */
};

/* Stream decoder: feed it bytes as they arrive from the serial line. */
struct cib_deframer {
  uint8_t body[CIB_FRAME_MAX_WIRE]; /* COBS body collected since the last delimiter */
  uint16_t n;                       /* bytes in body */
  uint8_t overflow;                 /* current body exceeded the buffer: discard until 0x00 */
  uint8_t raw[CIB_FRAME_MAX_RAW];   /* decoded frame (payload of the delivered cib_frame) */
  struct cib_frame_stats stats;
};

/* Reset a decoder and its counters. */
void cib_deframer_init(struct cib_deframer *d);

/* Feed one byte. Returns 1 and fills *out when the byte completes a valid frame, 0 otherwise. */
int cib_deframer_push(struct cib_deframer *d, uint8_t byte, struct cib_frame *out);

/* ---- dispatch by fingerprint -------------------------------------------------------------- */

/* A handler gets the whole frame (the payload still starts with the fingerprint) and returns a code
 * from proto/codes.def (CIB_OK, or why the message was refused). */
typedef int (*cib_frame_handler)(void *ctx, const struct cib_frame *frame);

struct cib_dispatch_entry {
  int64_t fingerprint;       /* LCM type hash, e.g. __cib_home_get_hash() */
  cib_frame_handler handler; /* called for frames of that type */
};

/* Call the handler whose fingerprint matches the frame's. Returns its result, or CIB_ERR_UNKNOWN_TYPE
 * if no entry matches. */
int cib_dispatch(const struct cib_dispatch_entry *table, size_t n, void *ctx, const struct cib_frame *frame);

/* ---- sequence arithmetic ------------------------------------------------------------------ */

/* Signed distance b - a in the 16-bit sequence space (-32768 .. 32767): > 0 when b is after a. */
int32_t cib_seq_diff(uint16_t a, uint16_t b);

/* ---- reliable commands, host side --------------------------------------------------------- */

#define CIB_TX_WINDOW 4          /* commands in flight at once */
#define CIB_RTO_MIN_US 20000u    /* retransmission timeout bounds (us) */
#define CIB_RTO_MAX_US 2000000u

struct cib_rel_tx_slot {
  uint8_t used;
  uint8_t tries;           /* transmissions so far */
  uint16_t seq;
  uint16_t wire_len;
  uint64_t sent_us;        /* time of the last transmission (us) */
  uint64_t deadline_us;    /* retransmit when now passes this (us) */
  uint8_t wire[CIB_FRAME_MAX_WIRE];
};

struct cib_rel_tx_stats {
  uint32_t sent;           /* commands accepted by cib_rel_tx_send */
  uint32_t acked;          /* commands acknowledged */
  uint32_t retransmits;    /* retransmissions */
  uint32_t gave_up;        /* commands that exhausted max_tries */
  uint32_t stray_acks;     /* acks for no command in flight (duplicates, late) */
};

/* Sender of reliable commands. Round-trip estimate as TCP's (RFC 6298): srtt, rttvar, rto = srtt +
 * 4 rttvar, clamped; samples only from commands sent once (Karn); the timeout doubles on retransmit. */
struct cib_rel_tx {
  uint16_t next_seq;       /* seq of the next command */
  uint8_t synced;          /* an ack has been seen since init/resync: frames no longer carry SYNC */
  uint8_t max_tries;       /* transmissions before giving up on a command */
  uint32_t srtt_us, rttvar_us, rto_us;
  uint8_t have_rtt;
  struct cib_rel_tx_slot slots[CIB_TX_WINDOW];
  struct cib_rel_tx_stats stats;
};

/* Initialise with a first seq (use a random one: it keeps a new host session apart from an old one),
 * the initial timeout and the number of transmissions before a command is given up. */
void cib_rel_tx_init(struct cib_rel_tx *tx, uint16_t first_seq, uint32_t initial_rto_us, uint8_t max_tries);

/* The firmware was reset (its boot id changed): it lost its state and its command history. The
 * commands in flight are dropped, since whether each was executed before the reset is unknowable and
 * executing one again on a reset machine (a relative move, a block) would be wrong: their seqs are
 * written to dropped[0 .. max-1] and their number returned, so that the caller can decide what to
 * send again after it has re-identified and re-configured the firmware. The next command carries
 * SYNC. The caller must also drop acks of the previous boot (cib.ack carries the boot id). */
int cib_rel_tx_resync(struct cib_rel_tx *tx, uint16_t *dropped, int max);

/* Frame a command for sending now. On success returns CIB_OK, stores its seq and points *wire at the
 * bytes to write (valid until the slot is freed). Returns CIB_ERR_QUEUE_FULL when the window is full
 * (before the first ack, the window is one command), CIB_ERR_BAD_ARGUMENT for an empty or too long
 * payload. */
int cib_rel_tx_send(struct cib_rel_tx *tx, const uint8_t *payload, size_t len, uint64_t now_us,
                    uint16_t *seq, const uint8_t **wire, size_t *wire_len);

/* An ack for seq arrived. Returns 1 if it completed a command in flight, 0 for a stray ack. */
int cib_rel_tx_on_ack(struct cib_rel_tx *tx, uint16_t seq, uint64_t now_us);

/* Work due at now. Returns 1 with *wire set when a command must be retransmitted (call again: more may
 * be due), -1 with *seq set when a command exhausted its tries (it is removed), 0 when nothing is due. */
int cib_rel_tx_poll(struct cib_rel_tx *tx, uint64_t now_us, uint16_t *seq, const uint8_t **wire, size_t *wire_len);

/* Number of commands in flight. */
int cib_rel_tx_in_flight(const struct cib_rel_tx *tx);

/* ---- reliable commands, firmware side ----------------------------------------------------- */

#define CIB_RX_ACK_HISTORY 8  /* acks remembered for duplicate suppression (> CIB_TX_WINDOW) */
#define CIB_ACK_MAX 64        /* largest stored ack payload (bytes) */

enum cib_rel_rx_verdict {
  CIB_RX_EXECUTE = 0,      /* new command in order: execute it, then cib_rel_rx_store_ack */
  CIB_RX_DUPLICATE = 1,    /* already executed: resend the stored ack (cib_rel_rx_stored_ack) */
  CIB_RX_OUT_OF_ORDER = 2  /* ahead of the expected seq or before any SYNC: drop, it will come again */
};

struct cib_rel_rx {
  uint8_t synced;          /* a SYNC frame has set the expected seq */
  uint16_t expected;       /* next seq to execute */
  uint8_t next_slot;       /* ring index for the next stored ack */
  struct {
    uint8_t valid;
    uint16_t seq;
    uint8_t len;
    uint8_t ack[CIB_ACK_MAX];
  } history[CIB_RX_ACK_HISTORY];
  uint32_t duplicates;     /* duplicates suppressed */
  uint32_t out_of_order;   /* frames dropped as out of order */
};

/* Reset (at boot): the next accepted command must carry SYNC. */
void cib_rel_rx_init(struct cib_rel_rx *rx);

/* Classify a received reliable frame by its seq and flags. */
enum cib_rel_rx_verdict cib_rel_rx_check(struct cib_rel_rx *rx, uint16_t seq, uint8_t flags);

/* Remember the ack payload sent for seq so that a duplicate gets the same answer. Payloads longer
 * than CIB_ACK_MAX are not stored (a duplicate then gets no answer and is retransmitted again). */
void cib_rel_rx_store_ack(struct cib_rel_rx *rx, uint16_t seq, const uint8_t *ack, size_t len);

/* The stored ack payload of seq, or NULL if it is no longer remembered. */
const uint8_t *cib_rel_rx_stored_ack(const struct cib_rel_rx *rx, uint16_t seq, size_t *len);

/* ---- events, firmware side ---------------------------------------------------------------- */

#define CIB_EVENT_RING 16        /* events kept for resending */
#define CIB_EVENT_MAX_WIRE 96    /* largest event frame kept (bytes on the wire) */

struct cib_event_tx {
  uint16_t next_seq;       /* seq of the next event (0 after boot) */
  struct {
    uint8_t valid;
    uint16_t seq;
    uint8_t len;
    uint8_t wire[CIB_EVENT_MAX_WIRE];
  } ring[CIB_EVENT_RING];
};

/* Reset at boot: events are numbered from 0. */
void cib_event_tx_init(struct cib_event_tx *tx);

/* Frame an event with the next seq into out and keep a copy for resending. Returns the wire length,
 * or 0 if the payload is invalid or the frame does not fit in cap or in a ring slot. */
size_t cib_event_tx_send(struct cib_event_tx *tx, const uint8_t *payload, size_t len, uint8_t *out, size_t cap);

/* The stored frame of event seq, marked CIB_FLAG_RESENT, copied into out. Returns its length, or 0 if
 * the event has left the ring (or was never sent). */
size_t cib_event_tx_resend(const struct cib_event_tx *tx, uint16_t seq, uint8_t *out, size_t cap);

/* ---- events, host side -------------------------------------------------------------------- */

#define CIB_EVENT_WINDOW 64      /* how far back late events are still accepted */

enum cib_event_rx_verdict {
  CIB_EVENT_DELIVER = 0,   /* new event: hand it on */
  CIB_EVENT_DUPLICATE = 1  /* seen before or too old: drop it */
};

struct cib_event_rx {
  uint8_t synced;          /* a first event has set the sequence */
  uint16_t highest;        /* highest seq seen */
  uint64_t seen;           /* bit k set: event highest - k was received */
  uint32_t delivered, duplicates, late, gaps_opened;
};

/* Reset. expect_zero = 1 after the firmware was reset (its boot id changed): events are numbered from
 * 0, so a first event with seq 3 reveals that 0..2 are missing. expect_zero = 0 when joining a
 * firmware that has been running: the first event seen starts the sequence. */
void cib_event_rx_init(struct cib_event_rx *rx, int expect_zero);

/* Classify a received event seq (and record it). */
enum cib_event_rx_verdict cib_event_rx_accept(struct cib_event_rx *rx, uint16_t seq);

/* The oldest run of missing events inside the window, as first..last (inclusive). Returns 1 if there
 * is one, 0 if nothing is missing. */
int cib_event_rx_missing(const struct cib_event_rx *rx, uint16_t *first, uint16_t *last);

/* The firmware reported (in its status) that next_seq is the seq of its next event: events before it
 * that never arrived count as missing, so even a lost last event is noticed. Before the first event
 * of a firmware joined while running, it sets the sequence instead (events before next_seq are
 * before the join), so that a lost first event is noticed too. */
void cib_event_rx_note_sent(struct cib_event_rx *rx, uint16_t next_seq);

/* Give up on events older than seq (the firmware reported them lost): they no longer count as missing. */
void cib_event_rx_forget_before(struct cib_event_rx *rx, uint16_t seq);

#ifdef __cplusplus
}
#endif
#endif /* CIB_FRAME_H */
