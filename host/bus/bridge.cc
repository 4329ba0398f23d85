#include "bridge.h"

#include <chrono>
#include <stdexcept>

#include "cib/codes.h"  // CIB_OK

namespace cib::bus {

namespace {

int64_t EpochUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

Bridge::Bridge(const std::string& url, Handler handler, ErrorSink on_error, CommandLimits limits)
    : url_(url), lcm_(url), handler_(std::move(handler)), on_error_(std::move(on_error)), limits_(limits) {
  if (!lcm_.good())
    throw std::runtime_error("cannot open the LCM bus at " + url +
                             " (for UDP multicast on this host only: sudo ip route add 224.0.0.0/4 dev lo)");
  lcm_.subscribe(kCommandChannel, &Bridge::OnCommand, this);
}

Bridge::~Bridge() { Stop(); }

void Bridge::Start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] {
    while (!stop_) lcm_.handleTimeout(50);
  });
}

void Bridge::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

bool Bridge::RepublishFirmware(const std::string& type, const uint8_t* data, size_t n) {
  const char* channel = ChannelForLinkType(type);
  if (!channel) return false;
  std::lock_guard<std::mutex> l(publish_mu_);
  if (lcm_.publish(channel, data, static_cast<unsigned>(n)) != 0) {
    stats_publish_errors_++;
    return false;
  }
  republished_++;
  return true;
}

void Bridge::SendResult(const cib::station_command& c, int status, const std::string& field, const std::string& message) {
  cib::command_result r;
  r.utime = EpochUs();
  r.request_id = c.request_id;
  r.client = c.client;
  r.action = c.action;
  r.status = static_cast<int16_t>(status);
  r.field = field;
  r.message = message;
  Publish(kCommandResultChannel, r);
}

void Bridge::OnCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  cib::station_command c;
  if (c.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) {
    malformed_++;
    if (on_error_)
      on_error_("malformed message on channel " + channel + " (" + std::to_string(rbuf->data_size) +
                " bytes, not a cib.station_command): dropped");
    return;
  }
  commands_++;
  const CommandCheck check = CheckCommand(c, limits_);
  if (!check.ok()) {
    refused_++;
    SendResult(c, check.status, check.field, ActionName(c.action) + ": " + check.message);
    return;
  }
  if (!handler_) {
    SendResult(c, CIB_ERR_NOT_RUNNING, "", "no command handler");
    return;
  }
  handler_(c, [this, c](int status, const std::string& field, const std::string& message) { SendResult(c, status, field, message); });
}

BridgeStats Bridge::stats() const {
  BridgeStats s;
  s.republished = republished_;
  s.published = published_;
  s.commands = commands_;
  s.refused = refused_;
  s.malformed = malformed_;
  s.publish_errors = stats_publish_errors_;
  return s;
}

}  // namespace cib::bus
