// `cib replay`: the messages of a session, decoded, one line each.
//
//   cib replay LOG.lcm                   read an lcm-logger file directly (lcm::LogFile)
//   cib replay --listen [--url U] [--record OUT.lcm] [--seconds S]
//                                        print (and record) what is on the bus, e.g. a session
//                                        that `lcm-logplayer LOG.lcm` replays
//
// Messages are recognised by their LCM fingerprint (the first 8 bytes of every LCM message), not by
// the channel name, so a log recorded with other channel names still decodes. Unknown messages are
// listed with their channel and size. Exit 0; 2 for a log that cannot be read.
#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "bus/bus_socket.h"
#include "bus/channels.h"
#include "cib/ack.hpp"
#include "cib/block_event.hpp"
#include "cib/block_solution.hpp"
#include "cib/command_result.hpp"
#include "cib/fault_event.hpp"
#include "cib/frame_meta.hpp"
#include "cib/homing_result.hpp"
#include "cib/identify_reply.hpp"
#include "cib/link_status.hpp"
#include "cib/pong.hpp"
#include "cib/session_state.hpp"
#include "cib/station_command.hpp"
#include "cib/status.hpp"
#include "cib/trigger_event.hpp"
#include "commands.h"

namespace {

using Printer = std::function<std::string(const void* data, int n)>;

// One decoder per known type: fingerprint -> "type: fields".
template <typename T>
std::pair<int64_t, Printer> Decoder(std::function<std::string(const T&)> fields) {
  return {T::getHash(), [fields](const void* data, int n) -> std::string {
            T m;
            if (m.decode(data, 0, n) < 0) return std::string(T::getTypeName()) + ": (does not decode)";
            return std::string(T::getTypeName()) + ": " + fields(m);
          }};
}

std::string Fmt(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string Fmt(const char* f, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

const std::map<int64_t, Printer>& Decoders() {
  static const std::map<int64_t, Printer> table = [] {
    std::map<int64_t, Printer> t;
    t.insert(Decoder<cib::status>([](const cib::status& m) {
      return Fmt("state %d position %d homed %d faults 0x%x block %d stop %d", m.state, m.position, m.homed,
                 static_cast<unsigned>(m.faults), m.block, m.stop);
    }));
    t.insert(Decoder<cib::trigger_event>([](const cib::trigger_event& m) {
      return Fmt("block %d stop %d attempt %d result %d position %d exposure %" PRId64 "..%" PRId64 " us", m.block,
                 m.stop, m.attempt, m.result, m.position, m.t_exposure_start_us, m.t_exposure_end_us);
    }));
    t.insert(Decoder<cib::fault_event>([](const cib::fault_event& m) {
      return Fmt("code %d detail %d position %d", m.code, m.detail, m.position);
    }));
    t.insert(Decoder<cib::homing_result>([](const cib::homing_result& m) {
      return Fmt("status %d switch %d position %d", m.status, m.switch_position, m.position);
    }));
    t.insert(Decoder<cib::block_event>([](const cib::block_event& m) {
      return Fmt("block %d stop %d kind %d status %d", m.block, m.stop, m.kind, m.status);
    }));
    t.insert(Decoder<cib::frame_meta>([](const cib::frame_meta& m) {
      return Fmt("%s block %d stop %d attempt %d alpha %.5f deg (sigma %.5f) %s", m.image_id.c_str(), m.block, m.stop,
                 m.attempt, m.alpha_deg, m.alpha_sigma_deg, m.path.c_str());
    }));
    t.insert(Decoder<cib::session_state>([](const cib::session_state& m) {
      return Fmt("%s [%s] block %d %d/%d stops, %d frames, %d reshoots: %s", m.session.c_str(), m.state.c_str(),
                 m.block, m.stops_done, m.stops_total, m.frames, m.reshoots, m.message.c_str());
    }));
    t.insert(Decoder<cib::block_solution>([](const cib::block_solution& m) {
      return Fmt("%s blocks %s converged %d sigma0 %.4f redundancy %d points %d rejected %d solve %.3f s", m.session.c_str(),
                 m.blocks.c_str(), m.converged, m.sigma0, m.redundancy, m.n_points, m.n_rejected, m.solve_seconds);
    }));
    t.insert(Decoder<cib::station_command>([](const cib::station_command& m) {
      return Fmt("request %" PRId64 " from %s action %d angle %.4f deg relative %d", m.request_id, m.client.c_str(),
                 m.action, m.angle_deg, m.relative);
    }));
    t.insert(Decoder<cib::command_result>([](const cib::command_result& m) {
      return Fmt("request %" PRId64 " action %d status %d %s%s%s", m.request_id, m.action, m.status, m.field.c_str(),
                 m.field.empty() ? "" : ": ", m.message.c_str());
    }));
    t.insert(Decoder<cib::pong>([](const cib::pong& m) {
      return Fmt("id %d mcu %" PRId64 " us host %" PRId64 " us", m.id, m.mcu_time_us, m.host_time_us);
    }));
    t.insert(Decoder<cib::ack>([](const cib::ack& m) {
      return Fmt("seq %d status %d detail %d", m.command_seq, m.status, m.detail);
    }));
    t.insert(Decoder<cib::identify_reply>([](const cib::identify_reply& m) {
      return Fmt("port %d firmware %d protocol %d boot id %" PRId64, m.port, m.firmware_version, m.protocol_version,
                 m.boot_id);
    }));
    t.insert(Decoder<cib::link_status>([](const cib::link_status& m) {
      return Fmt("%s [%s] clock residual %.0f us, %d commands, %d retransmits, %d crc errors, %d resets",
                 m.port.c_str(), m.state.c_str(), m.clock_residual_us, m.commands_sent, m.retransmits, m.crc_errors,
                 m.resets);
    }));
    return t;
  }();
  return table;
}

// "t=+12.345678 CHANNEL type: fields"
std::string Line(int64_t t_us, int64_t t0_us, const std::string& channel, const void* data, int n) {
  std::string body = Fmt("(%d bytes, unknown type)", n);
  if (n >= 8) {
    int64_t hash = 0;
    const auto* b = static_cast<const uint8_t*>(data);
    for (int i = 0; i < 8; ++i) hash = static_cast<int64_t>((static_cast<uint64_t>(hash) << 8) | b[i]);
    const auto& d = Decoders();
    auto it = d.find(hash);
    if (it != d.end()) body = it->second(data, n);
  }
  return Fmt("t=+%.6f %s ", static_cast<double>(t_us - t0_us) * 1e-6, channel.c_str()) + body;
}

volatile std::sig_atomic_t g_stop = 0;

constexpr uint8_t kLcmLogMarker[4] = {0xED, 0xA1, 0xDA, 0x01};  // every event of an lcm-logger file starts with it

// Prints the events of a log file; see the exit codes at the top.
int ReplayLog(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    std::cerr << "cib replay: log: " << path << " is a directory, not an LCM log\n";
    return cib::cli::kExitInvalidInput;
  }
  std::FILE* probe = std::fopen(path.c_str(), "rb");
  if (!probe) {
    std::cerr << "cib replay: log: cannot read " << path << " (" << std::strerror(errno) << ")\n";
    return cib::cli::kExitInvalidInput;
  }
  uint8_t head[4] = {0, 0, 0, 0};
  const size_t got = std::fread(head, 1, sizeof head, probe);
  std::fseek(probe, 0, SEEK_END);
  const long size = std::ftell(probe);
  std::fclose(probe);
  if (size > 0 && (got < sizeof head || std::memcmp(head, kLcmLogMarker, sizeof head) != 0)) {
    std::cerr << "cib replay: log: " << path << " is not an LCM log (it does not start with the event marker "
              << "0xEDA1DA01 that lcm-logger writes)\n";
    return cib::cli::kExitInvalidInput;
  }
  lcm::LogFile in(path, "r");
  if (!in.good()) {
    std::cerr << "cib replay: log: cannot read " << path << "\n";
    return cib::cli::kExitInvalidInput;
  }
  int64_t t0 = -1, count = 0;
  long end = 0;  // where the last whole event ends
  while (const lcm::LogEvent* e = in.readNextEvent()) {
    if (t0 < 0) t0 = e->timestamp;
    std::cout << Line(e->timestamp, t0, e->channel, e->data, e->datalen) << "\n";
    ++count;
    end = std::ftell(in.getFilePtr());
  }
  std::cout << count << " messages\n";
  if (end >= 0 && end < size) {
    std::cerr << "cib replay: log: " << path << " is damaged after byte " << end << " of " << size << " ("
              << count << " messages read before it)\n";
    return cib::cli::kExitNotConverged;
  }
  return cib::cli::kExitOk;
}

cib::cli::CommandRegistrar reg("replay", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("replay", "print a session's bus messages decoded: from an LCM log, or --listen");
  auto log = std::make_shared<std::string>();
  auto listen = std::make_shared<bool>(false);
  auto url = std::make_shared<std::string>(cib::bus::kDefaultUrl);
  auto record = std::make_shared<std::string>();
  auto seconds = std::make_shared<double>(0.0);
  auto channel = std::make_shared<std::string>(".*");
  cmd->add_option("log", *log, "LCM log file (lcm-logger) to read");
  cmd->add_flag("--listen", *listen, "subscribe to the bus instead (e.g. while lcm-logplayer plays a log)");
  cmd->add_option("--url", *url, "LCM URL for --listen");
  cmd->add_option("--record", *record, "with --listen: also write the messages to this LCM log");
  cmd->add_option("--seconds", *seconds, "with --listen: stop after this long (0 = until SIGINT)");
  cmd->add_option("--channel", *channel, "channel regex");
  return [=]() -> int {
    if (log->empty() == !*listen) {
      std::cerr << "cib replay: give a log file or --listen (one of them)\n";
      return cib::cli::kExitInvalidInput;
    }
    if (!log->empty()) return ReplayLog(*log);
    if (!(*seconds >= 0.0) || !std::isfinite(*seconds)) {
      std::cerr << "cib replay: --seconds: must be >= 0 s, 0 for until SIGINT (got " << *seconds << ")\n";
      return cib::cli::kExitInvalidInput;
    }
    std::unique_ptr<lcm::LCM> bus;
    try {
      bus = cib::bus::OpenBus(*url);
    } catch (const std::exception& e) {
      std::cerr << "cib replay: --url: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
    lcm::LCM& lcm = *bus;
    std::unique_ptr<lcm::LogFile> out;
    if (!record->empty()) {
      out = std::make_unique<lcm::LogFile>(*record, "w");
      if (!out->good()) {
        std::cerr << "cib replay: --record: cannot write " << *record << "\n";
        return cib::cli::kExitInvalidInput;
      }
    }
    int64_t t0 = -1, count = 0;
    struct Sink {
      std::function<void(const lcm::ReceiveBuffer*, const std::string&)> f;
      void On(const lcm::ReceiveBuffer* rb, const std::string& ch) { f(rb, ch); }
    } sink{[&](const lcm::ReceiveBuffer* rb, const std::string& ch) {
      if (t0 < 0) t0 = rb->recv_utime;
      std::cout << Line(rb->recv_utime, t0, ch, rb->data, static_cast<int>(rb->data_size)) << std::endl;
      ++count;
      if (out) {
        lcm::LogEvent e{};
        e.eventnum = count;
        e.timestamp = rb->recv_utime;
        e.channel = ch;
        e.datalen = static_cast<int32_t>(rb->data_size);
        e.data = rb->data;
        out->writeEvent(&e);
      }
    }};
    lcm.subscribe(*channel, &Sink::On, &sink);
    // On stderr, so a script (or lcm-logplayer started after it) knows nothing is missed from here on.
    std::cerr << "cib replay: listening on " << *url << std::endl;
    std::signal(SIGINT, [](int) { g_stop = 1; });
    std::signal(SIGTERM, [](int) { g_stop = 1; });
    const auto start = std::chrono::steady_clock::now();
    while (!g_stop) {
      if (*seconds > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= *seconds)
        break;
      lcm.handleTimeout(100);
    }
    std::cout << count << " messages\n";
    return cib::cli::kExitOk;
  };
});

}  // namespace
