// MCU clock -> host clock, from ping/pong round trips (the approach of Klipper's klippy/clocksync.py).
//
// Each ping carries the host time at sending, t_send; the firmware answers at once with its own
// clock t_mcu; the pong arrives at t_recv. The MCU sampled its clock somewhere inside
// [t_send, t_recv], and with equal delays both ways at the midpoint, so each round trip gives a
// sample (t_mcu, t_mid = (t_send + t_recv) / 2) with an uncertainty of half its round trip. Round
// trips stretched by scheduling or a busy line are worse samples: of the last `window` samples
// only the fraction `keep_fraction` with the shortest round trips is used (minimum-round-trip
// filtering). A straight line is fitted through them by least squares:
//     t_host = t_mcu + offset + drift * (t_mcu - mcu_ref)
// offset: host minus MCU time at mcu_ref (the mean MCU time of the samples used), drift: the rate
// error of the MCU crystal against the host clock (dimensionless, reported in ppm). The residual
// is the RMS distance of the used samples from the line; it bounds how well a trigger time is
// placed on the host's time axis (plus the unknowable delay asymmetry, at most min_rtt / 2).
#ifndef CIB_LINK_CLOCK_SYNC_H
#define CIB_LINK_CLOCK_SYNC_H

#include <cstddef>
#include <cstdint>
#include <deque>

namespace cib::link {

struct ClockFit {
  bool valid = false;       // enough samples for a fit
  int64_t mcu_ref_us = 0;   // MCU time the line is expanded about (us)
  double offset_us = 0;     // host - MCU time at mcu_ref (us)
  double drift = 0;         // d(host - MCU)/d(MCU): MCU rate error (dimensionless; 1e-6 = 1 ppm)
  double residual_us = 0;   // RMS of the used samples about the line (us)
  double min_rtt_us = 0;    // shortest round trip in the window (us)
  size_t n_samples = 0;     // samples in the window
  size_t n_used = 0;        // samples that passed the round-trip filter
  double drift_ppm() const { return drift * 1e6; }
};

class ClockSync {
 public:
  struct Options {
    size_t window = 64;          // recent samples kept
    double keep_fraction = 0.5;  // share of the window, by shortest round trip, used in the fit
    size_t min_samples = 3;      // samples needed before the fit is valid
    double max_rtt_us = 50000;   // round trips longer than this are not samples at all (us)
  };
  ClockSync() : ClockSync(Options{}) {}
  explicit ClockSync(Options opt) : opt_(opt) {}

  // One ping/pong round trip: host times of sending and receiving, MCU time in the pong (us).
  // Returns false if the sample was rejected (negative or too long round trip).
  bool AddSample(int64_t host_send_us, int64_t host_recv_us, int64_t mcu_us);
  // Forget everything (the MCU was reset: its clock started again).
  void Reset();
  const ClockFit& fit() const { return fit_; }
  // Host time (us) of an MCU time; valid only when fit().valid.
  double HostFromMcu(int64_t mcu_us) const;
  // MCU time (us) of a host time; valid only when fit().valid.
  double McuFromHost(double host_us) const;

 private:
  struct Sample {
    int64_t mcu_us;
    double host_mid_us;
    double rtt_us;
  };
  void Refit();
  Options opt_;
  std::deque<Sample> samples_;
  ClockFit fit_;
};

}  // namespace cib::link

#endif
