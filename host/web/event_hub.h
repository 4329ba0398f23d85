// The live stream's fan-out (GET /events): the bus side publishes each event once; every viewer has
// a bounded queue of ready-made Server-Sent-Events frames that its connection thread drains.
//   * Publish never blocks on a viewer: a viewer whose queue is full loses its oldest frame (counted
//     in dropped()); the station and the other viewers are not slowed by a slow one.
//   * At most max_viewers viewers at once (each holds one of the server's threads): Join() gives
//     nullptr beyond that and the refusal is counted.
//   * Close() ends every stream (the server is stopping).
#ifndef CIB_WEB_EVENT_HUB_H
#define CIB_WEB_EVENT_HUB_H

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>

namespace cib::web {

class Viewer {
 public:
  // The next frame; "" if none came within timeout (send a keep-alive); nullopt once closed.
  std::optional<std::string> Next(std::chrono::milliseconds timeout);

 private:
  friend class EventHub;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::string> frames_;
  bool closed_ = false;
};

class EventHub {
 public:
  explicit EventHub(size_t max_viewers, size_t queue_frames = 512) : max_(max_viewers), queue_(queue_frames) {}
  // A new viewer whose stream starts with `first` (e.g. the current status), or nullptr when full.
  std::shared_ptr<Viewer> Join(const std::string& first);
  void Leave(const std::shared_ptr<Viewer>& v);
  // One SSE frame ("event: NAME\nid: N\ndata: DATA\n\n") to every viewer.
  void Publish(const std::string& event, const std::string& data);
  void Close();

  size_t viewers() const;
  size_t max_viewers() const { return max_; }
  uint64_t refused() const { return refused_; }
  uint64_t dropped() const { return dropped_; }
  uint64_t published() const { return seq_; }

  // The SSE frame of one event (data on one line: JSON has no raw newlines).
  static std::string Frame(const std::string& event, uint64_t id, const std::string& data);

 private:
  const size_t max_, queue_;
  mutable std::mutex mu_;
  std::set<std::shared_ptr<Viewer>> viewers_;
  bool closed_ = false;
  std::atomic<uint64_t> seq_{0}, refused_{0}, dropped_{0};
};

}  // namespace cib::web

#endif
