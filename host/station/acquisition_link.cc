#include "acquisition_link.h"

#include <memory>

namespace cib::station {

// ---- Inbox ------------------------------------------------------------------------------------

link::Link::Callbacks Inbox::Callbacks() {
  link::Link::Callbacks cb;
  cb.on_message = [this](const link::Incoming& m) { Push(m); };
  cb.on_reset = [this](const link::ResetInfo& r) { PushReset(r); };
  return cb;
}

void Inbox::Push(link::Incoming message) {
  std::function<void(const link::Incoming&)> observer;
  {
    std::lock_guard<std::mutex> lock(mu_);
    observer = observer_;
    messages_.push_back(message);
  }
  if (observer) observer(message);
  cv_.notify_one();
}

void Inbox::PushReset(const link::ResetInfo& reset) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    resets_.push_back(reset);
  }
  cv_.notify_one();
}

std::optional<link::Incoming> Inbox::Pop(int timeout_ms) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return !messages_.empty() || !resets_.empty(); });
  if (messages_.empty()) return std::nullopt;
  link::Incoming m = std::move(messages_.front());
  messages_.pop_front();
  return m;
}

std::vector<link::ResetInfo> Inbox::TakeResets() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<link::ResetInfo> r;
  r.swap(resets_);
  return r;
}

void Inbox::SetObserver(std::function<void(const link::Incoming&)> observer) {
  std::lock_guard<std::mutex> lock(mu_);
  observer_ = std::move(observer);
}

// ---- LinkAdapter ------------------------------------------------------------------------------

std::future<link::CommandResult> LinkAdapter::SendRaw(int64_t fingerprint, const char* type,
                                                      std::vector<uint8_t> payload) {
  auto done = std::make_shared<std::promise<link::CommandResult>>();
  auto future = done->get_future();
  link_.SendRaw(fingerprint, type, std::move(payload), [done](const link::CommandResult& r) { done->set_value(r); });
  return future;
}

}  // namespace cib::station
