// Unit tests of the framing library: CRC, COBS, frames, the stream decoder under corruption,
// dispatch, and the reliable-command and event sequence logic.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

extern "C" {
#include "cib/codes.h"
#include "cib/frame.h"
}

namespace {

using Bytes = std::vector<uint8_t>;

Bytes RandomBytes(std::mt19937& rng, size_t n, bool allow_zero = true) {
  Bytes b(n);
  for (auto& x : b) {
    x = static_cast<uint8_t>(rng());
    if (!allow_zero && x == 0) x = 1;
  }
  return b;
}

// A payload that looks like an LCM message: 8-byte fingerprint, then a body.
Bytes Payload(std::mt19937& rng, size_t n) { return RandomBytes(rng, n < 8 ? 8 : n); }

Bytes Encode(uint16_t seq, uint8_t flags, const Bytes& payload) {
  Bytes out(CIB_FRAME_MAX_WIRE);
  const size_t n = cib_frame_encode(seq, flags, payload.data(), payload.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

struct Delivered {
  uint16_t seq;
  uint8_t flags;
  Bytes payload;
};

std::vector<Delivered> Feed(cib_deframer* d, const Bytes& wire) {
  std::vector<Delivered> got;
  cib_frame f;
  for (uint8_t b : wire)
    if (cib_deframer_push(d, b, &f)) got.push_back({f.seq, f.flags, Bytes(f.payload, f.payload + f.len)});
  return got;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(cib_crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);
  EXPECT_EQ(cib_crc32(nullptr, 0), 0u);
}

TEST(Cobs, KnownVectors) {
  // From Cheshire & Baker / the Wikipedia examples.
  struct Case {
    Bytes in, out;
  } cases[] = {
      {{0x00}, {0x01, 0x01}},
      {{0x00, 0x00}, {0x01, 0x01, 0x01}},
      {{0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
      {{0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
      {{0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}},
  };
  for (const auto& c : cases) {
    Bytes out(16);
    const size_t n = cib_cobs_encode(c.in.data(), c.in.size(), out.data(), out.size());
    out.resize(n);
    EXPECT_EQ(out, c.out);
    Bytes back(16);
    const size_t m = cib_cobs_decode(c.out.data(), c.out.size(), back.data(), back.size());
    back.resize(m);
    EXPECT_EQ(back, c.in);
  }
}

TEST(Cobs, RoundTripAtEveryLengthAroundTheBlockBoundaries) {
  std::mt19937 rng(1);
  for (size_t len = 0; len < 600; ++len) {
    for (int zeros : {0, 1}) {
      Bytes in = RandomBytes(rng, len, zeros == 1);
      Bytes enc(len + len / 254 + 2);
      const size_t n = cib_cobs_encode(in.data(), in.size(), enc.data(), enc.size());
      ASSERT_GT(n, 0u) << len;
      ASSERT_LE(n, len + len / 254 + 1) << len;
      for (size_t i = 0; i < n; ++i) ASSERT_NE(enc[i], 0) << "zero in COBS output at " << i;
      Bytes dec(len + 1);
      const size_t m = cib_cobs_decode(enc.data(), n, dec.data(), dec.size());
      ASSERT_EQ(m, len);
      dec.resize(m);
      ASSERT_EQ(dec, in);
    }
  }
}

TEST(Cobs, EncodeRefusesASmallBufferAndDecodeRefusesBadInput) {
  Bytes in(300, 0x55), out(300);
  EXPECT_EQ(cib_cobs_encode(in.data(), in.size(), out.data(), out.size()), 0u);
  const Bytes with_zero = {0x03, 0x11, 0x00};
  Bytes dec(8);
  EXPECT_EQ(cib_cobs_decode(with_zero.data(), with_zero.size(), dec.data(), dec.size()), (size_t)-1);
  const Bytes runs_past = {0x05, 0x11, 0x22};
  EXPECT_EQ(cib_cobs_decode(runs_past.data(), runs_past.size(), dec.data(), dec.size()), (size_t)-1);
}

TEST(Frame, RoundTripKeepsSeqFlagsAndPayload) {
  std::mt19937 rng(2);
  cib_deframer d;
  cib_deframer_init(&d);
  for (size_t len : {8, 9, 100, 253, 254, 255, 256, 399, 400}) {
    const Bytes p = Payload(rng, len);
    const Bytes wire = Encode(static_cast<uint16_t>(len * 7), CIB_FLAG_EVENT, p);
    ASSERT_FALSE(wire.empty());
    ASSERT_LE(wire.size(), static_cast<size_t>(CIB_FRAME_MAX_WIRE));
    EXPECT_EQ(wire.back(), 0x00);
    auto got = Feed(&d, wire);
    ASSERT_EQ(got.size(), 1u) << len;
    EXPECT_EQ(got[0].seq, len * 7);
    EXPECT_EQ(got[0].flags, CIB_FLAG_EVENT);
    EXPECT_EQ(got[0].payload, p);
  }
  EXPECT_EQ(d.stats.frames_ok, 9u);
}

TEST(Frame, EncodeRefusesEmptyAndOversizedPayloads) {
  Bytes out(CIB_FRAME_MAX_WIRE + 10);
  uint8_t one = 1;
  EXPECT_EQ(cib_frame_encode(0, 0, &one, 0, out.data(), out.size()), 0u);
  Bytes big(CIB_FRAME_MAX_PAYLOAD + 1, 7);
  EXPECT_EQ(cib_frame_encode(0, 0, big.data(), big.size(), out.data(), out.size()), 0u);
  Bytes p(50, 3);
  EXPECT_EQ(cib_frame_encode(0, 0, p.data(), p.size(), out.data(), 20), 0u);
}

TEST(Frame, FingerprintIsTheBigEndianFirstEightBytes) {
  const uint8_t p[9] = {0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0, 0x01};
  cib_frame f{0, 0, 9, p};
  EXPECT_EQ(static_cast<uint64_t>(cib_frame_fingerprint(&f)), 0x123456789ABCDEF0ull);
  f.len = 7;
  EXPECT_EQ(cib_frame_fingerprint(&f), 0);
}

// The decoder under random damage: it never delivers a frame that was not sent, delivers every
// undamaged frame, and its counters account for every damaged one.
TEST(Deframer, CorruptionNeverDeliversAWrongFrameAndResynchronises) {
  std::mt19937 rng(3);
  cib_deframer d;
  cib_deframer_init(&d);
  size_t undamaged = 0, delivered_total = 0, damaged = 0;
  for (int round = 0; round < 20000; ++round) {
    const Bytes p = Payload(rng, 8 + rng() % 120);
    const uint16_t seq = static_cast<uint16_t>(round);
    Bytes wire = Encode(seq, CIB_FLAG_EVENT, p);
    const int kind = static_cast<int>(rng() % 6);  // 0,1: intact; 2 flip; 3 drop; 4 insert; 5 duplicate byte
    const size_t at = rng() % wire.size();
    switch (kind) {
      case 2: wire[at] ^= static_cast<uint8_t>(1u << (rng() % 8)); break;
      case 3: wire.erase(wire.begin() + static_cast<long>(at)); break;
      case 4: wire.insert(wire.begin() + static_cast<long>(at), static_cast<uint8_t>(rng())); break;
      case 5: wire.insert(wire.begin() + static_cast<long>(at), wire[at]); break;
      default: break;
    }
    const bool intact = kind < 2;
    auto got = Feed(&d, wire);
    // A damaged frame may swallow the delimiter and merge with the next: feed a delimiter so that
    // every round starts clean, as the next frame's own delimiter would do.
    cib_frame f;
    if (cib_deframer_push(&d, 0x00, &f)) got.push_back({f.seq, f.flags, Bytes(f.payload, f.payload + f.len)});
    for (const auto& g : got) {
      // Anything delivered is exactly the frame that was sent this round.
      ASSERT_EQ(g.seq, seq) << "round " << round << " kind " << kind;
      ASSERT_EQ(g.payload, p) << "round " << round << " kind " << kind;
      ASSERT_EQ(g.flags, CIB_FLAG_EVENT);
    }
    ASSERT_LE(got.size(), 1u);
    if (intact) {
      ASSERT_EQ(got.size(), 1u) << "an intact frame was lost in round " << round;
      ++undamaged;
    } else if (got.empty()) {
      ++damaged;
    }
    delivered_total += got.size();
  }
  EXPECT_EQ(d.stats.frames_ok, delivered_total);
  EXPECT_GT(undamaged, 5000u);
  // Every damaged frame that was not delivered is counted under one of the reasons.
  const uint32_t dropped = d.stats.crc_errors + d.stats.cobs_errors + d.stats.too_long + d.stats.too_short;
  EXPECT_GE(dropped, damaged);
  EXPECT_GT(d.stats.crc_errors, 0u);
  EXPECT_GT(d.stats.cobs_errors + d.stats.too_short, 0u);
}

TEST(Deframer, GarbageLongerThanAFrameIsDiscardedUpToTheNextDelimiter) {
  std::mt19937 rng(4);
  cib_deframer d;
  cib_deframer_init(&d);
  Bytes garbage = RandomBytes(rng, 3 * CIB_FRAME_MAX_WIRE, false);
  const Bytes p = Payload(rng, 40);
  Bytes wire = garbage;
  wire.push_back(0);
  const Bytes frame = Encode(9, 0, p);
  wire.insert(wire.end(), frame.begin(), frame.end());
  auto got = Feed(&d, wire);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].payload, p);
  EXPECT_EQ(d.stats.too_long, 1u);
  EXPECT_EQ(d.stats.bytes_discarded, garbage.size());
}

TEST(Deframer, IdleDelimitersAreNotErrors) {
  cib_deframer d;
  cib_deframer_init(&d);
  auto got = Feed(&d, Bytes(10, 0));
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(d.stats.crc_errors + d.stats.cobs_errors + d.stats.too_short + d.stats.too_long, 0u);
}

int HandlerA(void* ctx, const cib_frame*) {
  ++*static_cast<int*>(ctx);
  return CIB_OK;
}
int HandlerB(void*, const cib_frame*) { return CIB_ERR_BUSY; }

TEST(Dispatch, CallsTheHandlerOfTheFingerprint) {
  const cib_dispatch_entry table[] = {{0x0102030405060708ll, HandlerA}, {0x1111111111111111ll, HandlerB}};
  uint8_t pa[10] = {1, 2, 3, 4, 5, 6, 7, 8, 0, 0};
  uint8_t pb[8];
  std::memset(pb, 0x11, 8);
  uint8_t pc[8] = {9, 9, 9, 9, 9, 9, 9, 9};
  int calls = 0;
  cib_frame f{0, 0, 10, pa};
  EXPECT_EQ(cib_dispatch(table, 2, &calls, &f), CIB_OK);
  EXPECT_EQ(calls, 1);
  f = {0, 0, 8, pb};
  EXPECT_EQ(cib_dispatch(table, 2, &calls, &f), CIB_ERR_BUSY);
  f = {0, 0, 8, pc};
  EXPECT_EQ(cib_dispatch(table, 2, &calls, &f), CIB_ERR_UNKNOWN_TYPE);
  EXPECT_EQ(calls, 1);
}

TEST(Seq, DifferenceWrapsAround) {
  EXPECT_EQ(cib_seq_diff(10, 12), 2);
  EXPECT_EQ(cib_seq_diff(12, 10), -2);
  EXPECT_EQ(cib_seq_diff(65535, 1), 2);
  EXPECT_EQ(cib_seq_diff(1, 65535), -2);
}

TEST(RelTx, WindowIsOneUntilTheFirstAckThenFull) {
  cib_rel_tx tx;
  cib_rel_tx_init(&tx, 65534, 50000, 5);
  uint8_t p[8] = {1};
  uint16_t seq;
  const uint8_t* wire;
  size_t n;
  ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, 0, &seq, &wire, &n), CIB_OK);
  EXPECT_EQ(seq, 65534);
  EXPECT_EQ(cib_rel_tx_send(&tx, p, 8, 0, &seq, &wire, &n), CIB_ERR_QUEUE_FULL);
  EXPECT_EQ(cib_rel_tx_on_ack(&tx, 65534, 1000), 1);
  for (int i = 0; i < CIB_TX_WINDOW; ++i) ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, 2000, &seq, &wire, &n), CIB_OK);
  EXPECT_EQ(seq, static_cast<uint16_t>(65534 + CIB_TX_WINDOW));  // wrapped
  EXPECT_EQ(cib_rel_tx_send(&tx, p, 8, 2000, &seq, &wire, &n), CIB_ERR_QUEUE_FULL);
  EXPECT_EQ(cib_rel_tx_on_ack(&tx, 12345, 3000), 0);
  EXPECT_EQ(tx.stats.stray_acks, 1u);
}

TEST(RelTx, FirstFramesCarrySyncLaterOnesDoNot) {
  cib_rel_tx tx;
  cib_rel_tx_init(&tx, 7, 50000, 5);
  uint8_t p[8] = {1};
  uint16_t seq;
  const uint8_t* wire;
  size_t n;
  cib_deframer d;
  cib_deframer_init(&d);
  ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, 0, &seq, &wire, &n), CIB_OK);
  auto got = Feed(&d, Bytes(wire, wire + n));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].flags, CIB_FLAG_RELIABLE | CIB_FLAG_SYNC);
  cib_rel_tx_on_ack(&tx, seq, 10);
  ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, 20, &seq, &wire, &n), CIB_OK);
  got = Feed(&d, Bytes(wire, wire + n));
  EXPECT_EQ(got[0].flags, CIB_FLAG_RELIABLE);
}

TEST(RelTx, RetransmitsWithBackoffAndGivesUp) {
  cib_rel_tx tx;
  cib_rel_tx_init(&tx, 0, 50000, 3);
  uint8_t p[8] = {1};
  uint16_t seq;
  const uint8_t* wire;
  size_t n;
  ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, 0, &seq, &wire, &n), CIB_OK);
  EXPECT_EQ(cib_rel_tx_poll(&tx, 49999, &seq, &wire, &n), 0);
  EXPECT_EQ(cib_rel_tx_poll(&tx, 50000, &seq, &wire, &n), 1);
  cib_deframer d;
  cib_deframer_init(&d);
  auto got = Feed(&d, Bytes(wire, wire + n));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].flags & CIB_FLAG_RESENT);
  // Second retransmission after twice the timeout.
  EXPECT_EQ(cib_rel_tx_poll(&tx, 50000 + 99999, &seq, &wire, &n), 0);
  EXPECT_EQ(cib_rel_tx_poll(&tx, 50000 + 100000, &seq, &wire, &n), 1);
  EXPECT_EQ(cib_rel_tx_poll(&tx, 10000000, &seq, &wire, &n), -1);
  EXPECT_EQ(seq, 0);
  EXPECT_EQ(cib_rel_tx_in_flight(&tx), 0);
  EXPECT_EQ(tx.stats.gave_up, 1u);
  EXPECT_EQ(tx.stats.retransmits, 2u);
}

TEST(RelTx, TimeoutAdaptsToTheMeasuredRoundTrip) {
  cib_rel_tx tx;
  cib_rel_tx_init(&tx, 0, 1000000, 5);
  uint8_t p[8] = {1};
  uint16_t seq;
  const uint8_t* wire;
  size_t n;
  uint64_t t = 0;
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, t, &seq, &wire, &n), CIB_OK);
    t += 8000;  // 8 ms round trip
    cib_rel_tx_on_ack(&tx, seq, t);
  }
  EXPECT_NEAR(static_cast<double>(tx.srtt_us), 8000.0, 200.0);
  EXPECT_EQ(tx.rto_us, static_cast<uint32_t>(CIB_RTO_MIN_US));  // 8 ms + 4 * ~0 is below the floor
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, t, &seq, &wire, &n), CIB_OK);
    t += 100000;  // the link slowed down to 100 ms
    cib_rel_tx_on_ack(&tx, seq, t);
  }
  EXPECT_GT(tx.rto_us, 100000u);
  EXPECT_LT(tx.rto_us, 200000u);
}

TEST(RelTx, ResyncDropsWhatIsInFlightAndSendsSyncAgain) {
  cib_rel_tx tx;
  cib_rel_tx_init(&tx, 100, 50000, 5);
  uint8_t p[8] = {1};
  uint16_t seq;
  const uint8_t* wire;
  size_t n;
  ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, 0, &seq, &wire, &n), CIB_OK);
  cib_rel_tx_on_ack(&tx, seq, 10);
  ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, 20, &seq, &wire, &n), CIB_OK);
  ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, 20, &seq, &wire, &n), CIB_OK);
  uint16_t dropped[CIB_TX_WINDOW];
  ASSERT_EQ(cib_rel_tx_resync(&tx, dropped, CIB_TX_WINDOW), 2);
  EXPECT_EQ(dropped[0] + dropped[1], 101 + 102);
  EXPECT_EQ(cib_rel_tx_in_flight(&tx), 0);
  ASSERT_EQ(cib_rel_tx_send(&tx, p, 8, 30, &seq, &wire, &n), CIB_OK);
  EXPECT_EQ(seq, 103);
  cib_deframer d;
  cib_deframer_init(&d);
  auto got = Feed(&d, Bytes(wire, wire + n));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].flags & CIB_FLAG_SYNC);
  EXPECT_EQ(cib_rel_tx_send(&tx, p, 8, 30, &seq, &wire, &n), CIB_ERR_QUEUE_FULL);  // one until acked
}

TEST(RelRx, ExecutesInOrderOnceAndSuppressesDuplicates) {
  cib_rel_rx rx;
  cib_rel_rx_init(&rx);
  // Before any SYNC, plain commands are out of order (the receiver does not know the base).
  EXPECT_EQ(cib_rel_rx_check(&rx, 100, CIB_FLAG_RELIABLE), CIB_RX_OUT_OF_ORDER);
  EXPECT_EQ(cib_rel_rx_check(&rx, 100, CIB_FLAG_RELIABLE | CIB_FLAG_SYNC), CIB_RX_EXECUTE);
  const uint8_t ack100[3] = {1, 0, 0};
  cib_rel_rx_store_ack(&rx, 100, ack100, 3);
  // The SYNC frame retransmitted (its ack was lost): a duplicate, answered with the same ack.
  EXPECT_EQ(cib_rel_rx_check(&rx, 100, CIB_FLAG_RELIABLE | CIB_FLAG_SYNC | CIB_FLAG_RESENT), CIB_RX_DUPLICATE);
  size_t len = 0;
  const uint8_t* stored = cib_rel_rx_stored_ack(&rx, 100, &len);
  ASSERT_NE(stored, nullptr);
  EXPECT_EQ(len, 3u);
  EXPECT_EQ(stored[0], 1);
  EXPECT_EQ(cib_rel_rx_check(&rx, 102, CIB_FLAG_RELIABLE), CIB_RX_OUT_OF_ORDER);  // 101 missing
  EXPECT_EQ(cib_rel_rx_check(&rx, 101, CIB_FLAG_RELIABLE), CIB_RX_EXECUTE);
  EXPECT_EQ(cib_rel_rx_check(&rx, 102, CIB_FLAG_RELIABLE), CIB_RX_EXECUTE);
  EXPECT_EQ(cib_rel_rx_check(&rx, 101, CIB_FLAG_RELIABLE), CIB_RX_DUPLICATE);
  EXPECT_EQ(rx.duplicates, 2u);
  // A new host session (SYNC with an unrelated seq) restarts the sequence.
  EXPECT_EQ(cib_rel_rx_check(&rx, 5000, CIB_FLAG_RELIABLE | CIB_FLAG_SYNC), CIB_RX_EXECUTE);
  EXPECT_EQ(cib_rel_rx_check(&rx, 5001, CIB_FLAG_RELIABLE), CIB_RX_EXECUTE);
}

TEST(RelRx, AckHistoryIsARing) {
  cib_rel_rx rx;
  cib_rel_rx_init(&rx);
  for (int s = 0; s < CIB_RX_ACK_HISTORY + 3; ++s) {
    const uint8_t a = static_cast<uint8_t>(s);
    cib_rel_rx_store_ack(&rx, static_cast<uint16_t>(s), &a, 1);
  }
  size_t len;
  EXPECT_EQ(cib_rel_rx_stored_ack(&rx, 0, &len), nullptr);
  const uint8_t* last = cib_rel_rx_stored_ack(&rx, CIB_RX_ACK_HISTORY + 2, &len);
  ASSERT_NE(last, nullptr);
  EXPECT_EQ(*last, CIB_RX_ACK_HISTORY + 2);
  Bytes big(CIB_ACK_MAX + 1, 1);
  cib_rel_rx_store_ack(&rx, 999, big.data(), big.size());
  EXPECT_EQ(cib_rel_rx_stored_ack(&rx, 999, &len), nullptr);
}

TEST(EventTx, RingKeepsTheLastEventsForResend) {
  cib_event_tx tx;
  cib_event_tx_init(&tx);
  std::mt19937 rng(5);
  std::vector<Bytes> sent;
  Bytes out(CIB_FRAME_MAX_WIRE);
  for (int i = 0; i < 40; ++i) {
    sent.push_back(Payload(rng, 30));
    ASSERT_GT(cib_event_tx_send(&tx, sent.back().data(), 30, out.data(), out.size()), 0u);
  }
  cib_deframer d;
  cib_deframer_init(&d);
  for (int s = 0; s < 40; ++s) {
    const size_t n = cib_event_tx_resend(&tx, static_cast<uint16_t>(s), out.data(), out.size());
    if (s < 40 - CIB_EVENT_RING) {
      EXPECT_EQ(n, 0u) << s;
      continue;
    }
    ASSERT_GT(n, 0u) << s;
    auto got = Feed(&d, Bytes(out.begin(), out.begin() + static_cast<long>(n)));
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].seq, s);
    EXPECT_EQ(got[0].flags, CIB_FLAG_EVENT | CIB_FLAG_RESENT);
    EXPECT_EQ(got[0].payload, sent[static_cast<size_t>(s)]);
  }
  EXPECT_EQ(cib_event_tx_resend(&tx, 40, out.data(), out.size()), 0u);  // not sent yet
  Bytes too_big(CIB_EVENT_MAX_WIRE, 1);
  EXPECT_EQ(cib_event_tx_send(&tx, too_big.data(), too_big.size(), out.data(), out.size()), 0u);
}

TEST(EventRx, DetectsGapsAcceptsLateEventsOnceAndDropsDuplicates) {
  cib_event_rx rx;
  cib_event_rx_init(&rx, 1);
  uint16_t first, last;
  EXPECT_EQ(cib_event_rx_missing(&rx, &first, &last), 0);
  EXPECT_EQ(cib_event_rx_accept(&rx, 0), CIB_EVENT_DELIVER);
  EXPECT_EQ(cib_event_rx_accept(&rx, 1), CIB_EVENT_DELIVER);
  EXPECT_EQ(cib_event_rx_accept(&rx, 5), CIB_EVENT_DELIVER);
  ASSERT_EQ(cib_event_rx_missing(&rx, &first, &last), 1);
  EXPECT_EQ(first, 2);
  EXPECT_EQ(last, 4);
  EXPECT_EQ(cib_event_rx_accept(&rx, 3), CIB_EVENT_DELIVER);  // late, fills part of the gap
  ASSERT_EQ(cib_event_rx_missing(&rx, &first, &last), 1);
  EXPECT_EQ(first, 2);
  EXPECT_EQ(last, 2);
  EXPECT_EQ(cib_event_rx_accept(&rx, 3), CIB_EVENT_DUPLICATE);
  EXPECT_EQ(cib_event_rx_accept(&rx, 5), CIB_EVENT_DUPLICATE);
  EXPECT_EQ(cib_event_rx_accept(&rx, 2), CIB_EVENT_DELIVER);
  ASSERT_EQ(cib_event_rx_missing(&rx, &first, &last), 1);
  EXPECT_EQ(first, 4);
  cib_event_rx_forget_before(&rx, 5);
  EXPECT_EQ(cib_event_rx_missing(&rx, &first, &last), 0);
}

TEST(EventRx, AfterAResetTheFirstEventsAreExpectedFromZero) {
  cib_event_rx rx;
  cib_event_rx_init(&rx, 1);
  EXPECT_EQ(cib_event_rx_accept(&rx, 3), CIB_EVENT_DELIVER);
  uint16_t first, last;
  ASSERT_EQ(cib_event_rx_missing(&rx, &first, &last), 1);
  EXPECT_EQ(first, 0);
  EXPECT_EQ(last, 2);
  // Joining a running firmware: the first event seen starts the sequence.
  cib_event_rx_init(&rx, 0);
  EXPECT_EQ(cib_event_rx_accept(&rx, 5000), CIB_EVENT_DELIVER);
  EXPECT_EQ(cib_event_rx_missing(&rx, &first, &last), 0);
  EXPECT_EQ(cib_event_rx_accept(&rx, 4999), CIB_EVENT_DUPLICATE);
}

TEST(EventRx, AJoinedFirmwaresFirstEventLostIsNoticedFromItsStatus) {
  cib_event_rx rx;
  cib_event_rx_init(&rx, 0);
  uint16_t first, last;
  cib_event_rx_note_sent(&rx, 7);  // first status after joining: events 0..6 were before us
  EXPECT_EQ(cib_event_rx_missing(&rx, &first, &last), 0);
  cib_event_rx_note_sent(&rx, 8);  // event 7 was sent and never arrived
  ASSERT_EQ(cib_event_rx_missing(&rx, &first, &last), 1);
  EXPECT_EQ(first, 7);
  EXPECT_EQ(last, 7);
  EXPECT_EQ(cib_event_rx_accept(&rx, 7), CIB_EVENT_DELIVER);  // its resend fills the gap
  EXPECT_EQ(cib_event_rx_missing(&rx, &first, &last), 0);
  EXPECT_EQ(cib_event_rx_accept(&rx, 6), CIB_EVENT_DUPLICATE);  // before the join
}

TEST(EventRx, EventsOlderThanTheWindowAreDuplicates) {
  cib_event_rx rx;
  cib_event_rx_init(&rx, 1);
  cib_event_rx_accept(&rx, 0);
  cib_event_rx_accept(&rx, 200);
  EXPECT_EQ(cib_event_rx_accept(&rx, 100), CIB_EVENT_DUPLICATE);
  EXPECT_EQ(cib_event_rx_accept(&rx, 180), CIB_EVENT_DELIVER);
}

}  // namespace
