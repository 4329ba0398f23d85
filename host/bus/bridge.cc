#include "bridge.h"

#include <chrono>
#include <stdexcept>

#include "bus_socket.h"
#include "cib/codes.h"  // CIB_OK

namespace cib::bus {

Bridge::Bridge(const std::string& url, Handler handler, ErrorSink on_error, BridgeOptions options)
    : url_(url), lcm_(OpenBus(url)), handler_(std::move(handler)), on_error_(std::move(on_error)),
      limits_(options.limits) {
  if (options.key) verifier_ = std::make_unique<CommandVerifier>(*options.key);
  lcm_->subscribe(kCommandChannel, &Bridge::OnCommand, this);
}

Bridge::~Bridge() { Stop(); }

void Bridge::Start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] {
    while (!stop_) lcm_->handleTimeout(50);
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
  if (lcm_->publish(channel, data, static_cast<unsigned>(n)) != 0) {
    stats_publish_errors_++;
    return false;
  }
  republished_++;
  return true;
}

void Bridge::SendResult(const cib::station_command& c, int status, const std::string& field, const std::string& message) {
  cib::command_result r;
  r.utime = EpochNowUs();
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
  if (c.action != cib::station_command::ESTOP) {
    const AuthCheck auth = verifier_ ? verifier_->Verify(c, EpochNowUs())
                                     : AuthCheck{false, "this station has no bus key: it takes only ESTOP"};
    if (!auth.ok) {
      unauthorized_++;
      if (on_error_) on_error_("refused " + ActionName(c.action) + " from \"" + c.client.substr(0, 64) + "\": " + auth.reason);
      SendResult(c, CIB_ERR_NOT_AUTHORIZED, "mac", ActionName(c.action) + " refused: " + auth.reason);
      return;
    }
  }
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
  s.unauthorized = unauthorized_;
  s.malformed = malformed_;
  s.publish_errors = stats_publish_errors_;
  return s;
}

}  // namespace cib::bus
