#include "support/fake_station_link.h"

#include <chrono>

#include "cib/codes.h"
#include "link/code_text.h"

namespace cib::testing {
namespace {

using Clock = std::chrono::steady_clock;

link::CommandResult Answer(int status, const std::string& type) {
  link::CommandResult r;
  r.status = status;
  r.type = type;
  r.message = CodeText(status);
  return r;
}

template <typename T>
T Decoded(const std::vector<uint8_t>& payload) {
  T m{};
  m.decode(payload.data(), 0, static_cast<int>(payload.size()));
  return m;
}

}  // namespace

FakeStationLink::FakeStationLink(Options options) : opt_(options) {}

FakeStationLink::~FakeStationLink() {
  {
    std::lock_guard<std::mutex> l(mu_);
    ++generation_;
  }
  cv_.notify_all();
  JoinProgram();
}

void FakeStationLink::JoinProgram() {
  if (program_.joinable() && program_.get_id() != std::this_thread::get_id()) program_.join();
}

link::IdentifyResult FakeStationLink::WaitIdentified(std::chrono::milliseconds) {
  link::IdentifyResult r;
  r.status = CIB_OK;
  r.message = "fake firmware";
  return r;
}

bool FakeStationLink::HostFromMcu(int64_t mcu_us, int64_t* host_us) const {
  *host_us = mcu_us;
  return true;
}

template <typename T>
void FakeStationLink::Emit(const T& message) {
  link::Incoming m;
  m.fingerprint = T::getHash();
  m.type = T::getTypeName();
  m.payload = link::Encode(message);
  m.event = true;
  m.host_recv_us = link::HostNowUs();
  inbox_.Push(std::move(m));
}

std::future<link::CommandResult> FakeStationLink::SendRaw(int64_t fingerprint, const char* type,
                                                          std::vector<uint8_t> payload) {
  std::promise<link::CommandResult> done;
  done.set_value(Execute(type, fingerprint, payload));
  return done.get_future();
}

link::CommandResult FakeStationLink::Execute(const std::string& type, int64_t fingerprint,
                                             const std::vector<uint8_t>& payload) {
  std::unique_lock<std::mutex> l(mu_);
  commands_.push_back(type);
  if (reset_on_.erase(type)) {
    ResetLocked({type});
    link::CommandResult r = Answer(CIB_LINK_CLOSED, type);
    r.dropped_by_reset = true;
    return r;
  }
  if (fingerprint == cib::home::getHash()) {
    homed_ = homing_status_ == CIB_OK;
    cib::homing_result hr{};
    hr.mcu_time_us = link::HostNowUs();
    hr.status = static_cast<int16_t>(homing_status_);
    Emit(hr);
    return Answer(CIB_OK, type);
  }
  if (fingerprint == cib::run_block::getHash() || fingerprint == cib::shoot::getHash()) {
    if (!homed_) return Answer(CIB_ERR_NOT_HOMED, type);
    if (running_) return Answer(CIB_ERR_BUSY, type);
    Program p;
    if (fingerprint == cib::run_block::getHash()) {
      const auto rb = Decoded<cib::run_block>(payload);
      p.block = rb.block;
      p.first = rb.first_stop;
      p.n = rb.n_positions;
      p.positions.assign(rb.positions, rb.positions + rb.n_positions);
      p.host = rb.trigger == cib::run_block::TRIGGER_HOST;
      run_blocks_.push_back({rb.block, rb.first_stop});
    } else {
      const auto sh = Decoded<cib::shoot>(payload);
      p.block = sh.block;
      p.first = sh.stop;
      p.n = -1;  // a single stop
      p.positions = {sh.position};
      p.host = sh.trigger == cib::run_block::TRIGGER_HOST;
    }
    running_ = true;
    pause_ = abort_ = false;
    const int generation = ++generation_;
    l.unlock();
    cv_.notify_all();
    JoinProgram();
    program_ = std::thread([this, p, generation] { RunProgram(p, generation); });
    return Answer(CIB_OK, type);
  }
  if (fingerprint == cib::exposure_done::getHash()) {
    const auto ed = Decoded<cib::exposure_done>(payload);
    if (waiting_.first < 0 || exposed_) return Answer(CIB_ERR_NOT_RUNNING, type);
    if (waiting_ != std::make_pair<int, int>(ed.block, ed.stop)) return Answer(CIB_ERR_BAD_ARGUMENT, type);
    exposed_ = true;
    cv_.notify_all();
    return Answer(CIB_OK, type);
  }
  if (fingerprint == cib::program_control::getHash()) {
    const auto pc = Decoded<cib::program_control>(payload);
    if (!running_) return Answer(CIB_ERR_NOT_RUNNING, type);
    if (pc.action == cib::program_control::PAUSE) pause_ = true;
    if (pc.action == cib::program_control::RESUME) pause_ = false;
    if (pc.action == cib::program_control::ABORT) abort_ = true;
    cv_.notify_all();
    return Answer(CIB_OK, type);
  }
  return Answer(CIB_OK, type);  // clear_fault, configure, controlled_stop, ...
}

void FakeStationLink::RunProgram(Program p, int generation) {
  const bool single = p.n < 0;
  std::unique_lock<std::mutex> l(mu_);
  auto gone = [&] { return generation_ != generation; };
  if (!single) Event(cib::block_event::STARTED, p.block, -1, CIB_OK);
  const int end = single ? p.first + 1 : p.n;
  for (int k = p.first; k < end; ++k) {
    cv_.wait_for(l, std::chrono::milliseconds(opt_.stop_period_ms), [&] { return gone() || abort_; });
    if (gone()) return;
    if (abort_) break;
    Event(cib::block_event::STOP_REACHED, p.block, k, CIB_OK);
    std::function<bool(int, int)> hook = on_stop_;
    l.unlock();
    const bool deliver = !hook || hook(p.block, k);
    l.lock();
    if (gone()) return;
    const int32_t position = p.positions[single ? 0 : static_cast<size_t>(k)];
    if (p.host) {
      waiting_ = {p.block, k};
      exposed_ = false;
      cv_.wait(l, [&] { return gone() || abort_ || exposed_; });
      waiting_ = {-1, -1};
      if (gone()) return;
    } else if (deliver) {
      Trigger(p.block, k, position);
    } else {
      ++triggers_;  // shot, but its event never reaches the host
    }
    if (!single && pause_ && k + 1 < end) {
      Event(cib::block_event::PAUSED, p.block, k + 1, CIB_OK);
      cv_.wait(l, [&] { return gone() || !pause_ || abort_; });
      if (gone()) return;
      if (!abort_) Event(cib::block_event::RESUMED, p.block, k + 1, CIB_OK);
    }
  }
  running_ = false;
  Event(abort_ ? cib::block_event::ABORTED : cib::block_event::FINISHED, p.block, -1, CIB_OK);
}

void FakeStationLink::Trigger(int block, int stop, int32_t position) {
  cib::trigger_event te{};
  te.mcu_time_us = link::HostNowUs();
  te.block = static_cast<int16_t>(block);
  te.stop = static_cast<int16_t>(stop);
  te.result = CIB_OK;
  te.position = position;
  te.t_trigger_us = te.mcu_time_us - 1000;
  if (opt_.flash_sync) {
    te.t_exposure_start_us = te.t_trigger_us + 200;
    te.t_exposure_end_us = te.t_exposure_start_us + 500;
  }
  ++triggers_;
  Emit(te);
}

void FakeStationLink::Event(int kind, int block, int stop, int status) {
  cib::block_event be{};
  be.mcu_time_us = link::HostNowUs();
  be.block = static_cast<int16_t>(block);
  be.stop = static_cast<int16_t>(stop);
  be.kind = static_cast<int8_t>(kind);
  be.status = static_cast<int16_t>(status);
  Emit(be);
}

void FakeStationLink::OnStop(std::function<bool(int, int)> hook) {
  std::lock_guard<std::mutex> l(mu_);
  on_stop_ = std::move(hook);
}

void FakeStationLink::Reset() {
  std::lock_guard<std::mutex> l(mu_);
  ResetLocked({});
}

void FakeStationLink::ResetLocked(std::vector<std::string> dropped) {
  ++generation_;  // the program is gone, without an event
  running_ = pause_ = abort_ = homed_ = false;
  link::ResetInfo r;
  r.old_boot_id = boot_id_;
  r.new_boot_id = ++boot_id_;
  r.dropped = std::move(dropped);
  inbox_.PushReset(r);
  cv_.notify_all();
}

void FakeStationLink::ResetOnCommand(const std::string& type) {
  std::lock_guard<std::mutex> l(mu_);
  reset_on_.insert(type);
}

void FakeStationLink::Fault(int code, int32_t detail) {
  cib::fault_event fe{};
  fe.mcu_time_us = link::HostNowUs();
  fe.code = static_cast<int16_t>(code);
  fe.detail = detail;
  Emit(fe);
}

void FakeStationLink::SetHomingStatus(int code) {
  std::lock_guard<std::mutex> l(mu_);
  homing_status_ = code;
}

std::vector<std::string> FakeStationLink::commands() const {
  std::lock_guard<std::mutex> l(mu_);
  return commands_;
}

int FakeStationLink::count(const std::string& type) const {
  std::lock_guard<std::mutex> l(mu_);
  int n = 0;
  for (const std::string& c : commands_) n += c == type;
  return n;
}

std::vector<std::pair<int, int>> FakeStationLink::run_blocks() const {
  std::lock_guard<std::mutex> l(mu_);
  return run_blocks_;
}

int FakeStationLink::triggers() const {
  std::lock_guard<std::mutex> l(mu_);
  return triggers_;
}

int64_t FakeStationLink::boot_id() const {
  std::lock_guard<std::mutex> l(mu_);
  return boot_id_;
}

}  // namespace cib::testing
