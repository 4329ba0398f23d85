#include "event_hub.h"

namespace cib::web {

std::optional<std::string> Viewer::Next(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> l(mu_);
  cv_.wait_for(l, timeout, [this] { return closed_ || !frames_.empty(); });
  if (!frames_.empty()) {
    std::string f = std::move(frames_.front());
    frames_.pop_front();
    return f;
  }
  if (closed_) return std::nullopt;
  return std::string();
}

std::shared_ptr<Viewer> EventHub::Join(const std::string& first) {
  std::lock_guard<std::mutex> l(mu_);
  if (closed_ || viewers_.size() >= max_) {
    refused_++;
    return nullptr;
  }
  auto v = std::make_shared<Viewer>();
  if (!first.empty()) v->frames_.push_back(first);
  viewers_.insert(v);
  return v;
}

void EventHub::Leave(const std::shared_ptr<Viewer>& v) {
  std::lock_guard<std::mutex> l(mu_);
  viewers_.erase(v);
}

std::string EventHub::Frame(const std::string& event, uint64_t id, const std::string& data) {
  return "event: " + event + "\nid: " + std::to_string(id) + "\ndata: " + data + "\n\n";
}

void EventHub::Publish(const std::string& event, const std::string& data) {
  const std::string frame = Frame(event, ++seq_, data);
  std::lock_guard<std::mutex> l(mu_);
  for (const auto& v : viewers_) {
    {
      std::lock_guard<std::mutex> vl(v->mu_);
      if (v->frames_.size() >= queue_) {
        v->frames_.pop_front();
        dropped_++;
      }
      v->frames_.push_back(frame);
    }
    v->cv_.notify_one();
  }
}

void EventHub::Close() {
  std::lock_guard<std::mutex> l(mu_);
  closed_ = true;
  for (const auto& v : viewers_) {
    {
      std::lock_guard<std::mutex> vl(v->mu_);
      v->closed_ = true;
    }
    v->cv_.notify_all();
  }
}

size_t EventHub::viewers() const {
  std::lock_guard<std::mutex> l(mu_);
  return viewers_.size();
}

}  // namespace cib::web
