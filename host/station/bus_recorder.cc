#include "bus_recorder.h"

#include <stdexcept>

#include "bus/bus_socket.h"

namespace cib::station {

BusRecorder::BusRecorder(const std::string& url, const std::string& path) : lcm_(bus::OpenBus(url)) {
  log_ = std::make_unique<lcm::LogFile>(path, "w");
  if (!log_->good()) throw std::runtime_error("cannot write the bus log " + path);
  lcm_->subscribe(".*", &BusRecorder::On, this);
  thread_ = std::thread([this] {
    while (!stop_) lcm_->handleTimeout(50);
  });
}

BusRecorder::~BusRecorder() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  // Messages already queued in LCM are handled before the log closes.
  while (lcm_->handleTimeout(0) > 0) {
  }
}

void BusRecorder::On(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  lcm::LogEvent e;
  e.eventnum = events_;
  e.timestamp = rbuf->recv_utime;
  e.channel = channel;
  e.datalen = static_cast<int32_t>(rbuf->data_size);
  e.data = rbuf->data;
  std::lock_guard<std::mutex> l(mu_);
  if (log_->writeEvent(&e) == 0) events_++;
}

}  // namespace cib::station
