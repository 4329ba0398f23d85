// cibd against the firmware emulator, driven by the real `cib home/jog/status/stop` clients over
// LCM on loopback multicast. Each test starts its own cibd on its own UDP port, so parallel ctest
// runs and other engineers' daemons do not hear each other.
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "cib/command_result.hpp"
#include "cib/session_state.hpp"
#include "cib/station_command.hpp"
#include "bus/bus_key.h"
#include "bus/bus_socket.h"
#include "bus/command_auth.h"
#include "support/bus_support.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Out {
  int rc = -1;
  std::string text;  // stdout and stderr
};

Out Shell(const std::string& cmd) {
  Out o;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return o;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) o.text += buf;
  const int st = ::pclose(p);
  o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

using cib::test::UniqueBusUrl;

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cib::test::TestBusKey();  // CIB_BUS_KEY_FILE for cibd and the clients started below
    url_ = UniqueBusUrl(::testing::UnitTest::GetInstance()->random_seed() + salt_++);
    if (!cib::test::MulticastLoopsBack(url_))
      GTEST_SKIP() << "LCM multicast does not loop back on this machine: run `ip route add 224.0.0.0/4 dev lo`";
  }
  void TearDown() override {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_fd_ >= 0) ::close(out_fd_);
  }

  // Starts cibd with the emulator near its home switch (homing takes about two seconds).
  // config: a station.toml (its [bus] url must be url_, the session publishes there), or "".
  void StartDaemon(const std::string& config = "", bool emulator = true) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    pid_ = ::fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      ::dup2(fds[1], 2);
      ::close(fds[0]);
      if (!emulator)
        ::execl(CIBD_PATH, CIBD_PATH, "--config", config.c_str(), "--url", url_.c_str(), static_cast<char*>(nullptr));
      else if (config.empty())
        ::execl(CIBD_PATH, CIBD_PATH, "--emulator", "--emulator-program", CIB_EMULATOR_PATH, "--url", url_.c_str(),
                "--emulator-arg=--start-position=12000", static_cast<char*>(nullptr));
      else
        ::execl(CIBD_PATH, CIBD_PATH, "--emulator", "--emulator-program", CIB_EMULATOR_PATH, "--config",
                config.c_str(), "--emulator-arg=--start-position=12000", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    out_fd_ = fds[0];
    // Wait for "cibd: ready" (the bus thread runs), then for the link (first status).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    const std::string wait_for = emulator ? "link ready" : "cibd: ready";
    while (output_.find(wait_for) == std::string::npos && std::chrono::steady_clock::now() < deadline) ReadSome();
    ASSERT_NE(output_.find("cibd: ready"), std::string::npos) << output_;
    ASSERT_NE(output_.find(wait_for), std::string::npos) << output_;
  }
  void ReadSome() {
    char buf[512];
    fd_set set;
    FD_ZERO(&set);
    FD_SET(out_fd_, &set);
    timeval tv{0, 100000};
    if (::select(out_fd_ + 1, &set, nullptr, nullptr, &tv) > 0) {
      const ssize_t n = ::read(out_fd_, buf, sizeof buf);
      if (n > 0) output_.append(buf, static_cast<size_t>(n));
    }
  }
  // Reads what cibd printed until nothing more comes within 0.1 s; false then.
  bool ReadSomeMore() {
    const size_t before = output_.size();
    ReadSome();
    return output_.size() != before;
  }
  static std::string ReadFile(const std::string& path) {
    std::string text;
    if (FILE* f = std::fopen(path.c_str(), "r")) {
      char buf[4096];
      size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
      std::fclose(f);
    }
    return text;
  }
  // (block, stop) of every record of SESSION/frames.jsonl.
  static std::vector<std::pair<int, int>> FrameStops(const std::string& session) {
    std::vector<std::pair<int, int>> v;
    std::istringstream lines(ReadFile(session + "/frames.jsonl"));
    std::string line;
    while (std::getline(lines, line)) {
      if (line.empty()) continue;
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_object()) v.push_back({j.value("block", -1), j.value("stop", -1)});
    }
    return v;
  }
  Out Cib(const std::string& args) { return Shell(std::string(CIB_CLI_PATH) + " " + args + " --url '" + url_ + "'"); }
  // Polls `cib status` until its line contains what (or the time is up).
  Out StatusUntil(const std::string& what, int seconds) {
    Out o;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    do {
      o = Cib("status");
      if (o.text.find(what) != std::string::npos) return o;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    } while (std::chrono::steady_clock::now() < deadline);
    return o;
  }

  void RunBlock(bool leave_early);  // the RUN_BLOCK scenario (below)

  static int salt_;
  std::string url_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string output_;
};
int DaemonTest::salt_ = 0;

TEST_F(DaemonTest, RefusesJogBeforeHomingThenHomesJogsAndStops) {
  StartDaemon();
  Out s = StatusUntil("firmware idle", 10);
  EXPECT_EQ(s.rc, 0) << s.text;
  EXPECT_NE(s.text.find("not homed"), std::string::npos) << s.text;

  Out j = Cib("jog 10");
  EXPECT_EQ(j.rc, 1) << j.text;  // refused by state
  EXPECT_NE(j.text.find("not homed"), std::string::npos) << j.text;
  Out far = Cib("jog 400");
  EXPECT_EQ(far.rc, 2) << far.text;  // out of range: invalid input naming the field
  EXPECT_NE(far.text.find("angle_deg"), std::string::npos) << far.text;

  Out h = Cib("home");
  ASSERT_EQ(h.rc, 0) << h.text;
  s = StatusUntil("firmware idle, homed", 30);
  ASSERT_NE(s.text.find("firmware idle, homed"), std::string::npos) << s.text;

  Out j2 = Cib("jog 5");
  ASSERT_EQ(j2.rc, 0) << j2.text;
  s = StatusUntil("position 5.0000 deg", 20);
  EXPECT_NE(s.text.find("position 5.0000 deg"), std::string::npos) << s.text;
  Out j3 = Cib("jog -2.5 --relative");
  ASSERT_EQ(j3.rc, 0) << j3.text;
  s = StatusUntil("position 2.5000 deg", 20);
  EXPECT_NE(s.text.find("position 2.5000 deg"), std::string::npos) << s.text;

  Out st = Cib("stop");
  EXPECT_EQ(st.rc, 0) << st.text;
}

TEST_F(DaemonTest, EmergencyStopLatchesAFault) {
  StartDaemon();
  StatusUntil("firmware idle", 10);
  Out e = Cib("stop --estop");
  ASSERT_EQ(e.rc, 0) << e.text;
  Out s = StatusUntil("firmware fault", 10);
  EXPECT_NE(s.text.find("firmware fault"), std::string::npos) << s.text;
  // With a fault latched the firmware refuses homing: the client exits 1 with its code.
  Out h = Cib("home");
  EXPECT_EQ(h.rc, 1) << h.text;
}

TEST_F(DaemonTest, SigtermStopsCleanly) {
  StartDaemon();
  const pid_t daemon_pid = pid_;
  ASSERT_EQ(::kill(pid_, SIGTERM), 0);
  int st = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  pid_t r = 0;
  while ((r = ::waitpid(pid_, &st, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline) ReadSome();
  ASSERT_EQ(r, pid_) << "cibd did not exit after SIGTERM";
  pid_ = -1;
  for (int i = 0; i < 5; ++i) ReadSome();
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << output_;
  EXPECT_NE(output_.find("cibd: stopped"), std::string::npos) << output_;
  // Its emulator is gone too (it is named after cibd's pid).
  const std::string emu = "cibd-emulator-" + std::to_string(daemon_pid);
  EXPECT_NE(Shell("pgrep -f -- '" + emu + "$'").rc, 0) << "emulator " << emu << " still runs";
  // Nobody answers any more: the client says so and exits 1.
  Out s = Cib("status --timeout 0.5");
  EXPECT_EQ(s.rc, 1) << s.text;
  EXPECT_NE(s.text.find("is cibd running"), std::string::npos) << s.text;
}

// `cib replay --listen --record` records the bus while the clients talk to cibd; `cib replay LOG`
// decodes the file; lcm-logplayer plays it back into a listening `cib replay`.
TEST_F(DaemonTest, ReplayRecordsDecodesAndListensToLogplayer) {
  StartDaemon();
  const std::string log = "/tmp/cib_replay_test_" + std::to_string(::getpid()) + ".lcm";
  const std::string cib = CIB_CLI_PATH;
  // Each listener says when it is subscribed; the test goes on only then (no guessed sleeps).
  const auto wait_listening = [](FILE* f, std::string* text) {
    char line[512];
    while (std::fgets(line, sizeof line, f)) {
      *text += line;
      if (std::strstr(line, "cib replay: listening on")) return true;
    }
    return false;
  };
  FILE* rec = ::popen((cib + " replay --listen --url '" + url_ + "' --record " + log + " --seconds 6 2>&1").c_str(), "r");
  ASSERT_NE(rec, nullptr);
  std::string live;
  ASSERT_TRUE(wait_listening(rec, &live)) << live;
  EXPECT_EQ(Cib("status").rc, 0);
  EXPECT_EQ(Cib("jog 3").rc, 1);  // refused: not homed
  char buf[512];
  while (std::fgets(buf, sizeof buf, rec)) live += buf;
  ::pclose(rec);
  EXPECT_NE(live.find("station_command: request"), std::string::npos) << live;
  EXPECT_NE(live.find("CIB_STATUS status: state"), std::string::npos) << live;

  const Out dec = Shell(cib + " replay " + log);
  EXPECT_EQ(dec.rc, 0) << dec.text;
  EXPECT_NE(dec.text.find("CIB_COMMAND_RESULT command_result:"), std::string::npos) << dec.text;
  EXPECT_NE(dec.text.find("not homed"), std::string::npos) << dec.text;  // the refusal, decoded

  // lcm-logplayer into a listening `cib replay`. Stock LCM tools send on the default route's
  // interface while our sockets stay on loopback (bus/bus_socket.h): as docs/daemon.md says, give
  // them the loopback route. Done here in a network namespace of its own (only `lo`, the route to
  // it), so the machine's routes stay as they are; skipped where namespaces cannot be made.
  const std::string url2 = UniqueBusUrl(991);
  if (std::system("command -v lcm-logplayer > /dev/null 2>&1") == 0 &&
      Shell("unshare -n true").rc == 0) {
    const std::string out = log + ".played";
    // Listens longer than the log lasts (6 s), so a slow start of lcm-logplayer loses nothing.
    const Out played = Shell("unshare -n sh -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && "
                             "(" + cib + " replay --listen --url \"" + url2 + "\" --seconds 12 > " + out +
                             " 2>&1 &) && for i in $(seq 100); do grep -q listening " + out +
                             " && break; sleep 0.1; done; lcm-logplayer --lcm-url=\"" + url2 + "\" " + log +
                             "; sleep 12'; cat " + out);
    EXPECT_NE(played.text.find("command_result:"), std::string::npos) << played.text;
    std::remove(out.c_str());
  } else {
    std::fprintf(stderr, "lcm-logplayer part skipped: no lcm-logplayer or no network namespaces (unshare -n)\n");
  }
  EXPECT_EQ(Shell(cib + " replay /nonexistent.lcm").rc, 2);
  std::remove(log.c_str());
}

// Who may command cibd: a client holding another key is refused (exit 2, "mac does not match",
// nothing moves) and `cib status` counts it; a client with no key at all may still e-stop; an
// unsigned command published by hand is refused too.
TEST_F(DaemonTest, OnlyHoldersOfTheStationsKeyMayCommandButAnyoneMayEstop) {
  StartDaemon();
  ASSERT_EQ(StatusUntil("firmware idle", 10).rc, 0);
  const std::string other = "/tmp/cib_other_key_" + std::to_string(::getpid());
  std::remove(other.c_str());
  cib::bus::LoadOrCreateBusKey(other);
  const Out wrong = Shell("CIB_BUS_KEY_FILE=" + other + " " + CIB_CLI_PATH + " home --url '" + url_ + "'");
  EXPECT_EQ(wrong.rc, 2) << wrong.text;
  EXPECT_NE(wrong.text.find("mac does not match"), std::string::npos) << wrong.text;
  EXPECT_NE(wrong.text.find("ERR_NOT_AUTHORIZED"), std::string::npos) << wrong.text;
  const Out none = Shell("CIB_BUS_KEY_FILE=/nonexistent/bus.key " + std::string(CIB_CLI_PATH) + " home --url '" + url_ + "'");
  EXPECT_EQ(none.rc, 2) << none.text;
  EXPECT_NE(none.text.find("/nonexistent/bus.key"), std::string::npos) << none.text;
  {
    const std::unique_ptr<lcm::LCM> bus = cib::bus::OpenBus(url_);
    cib::station_command c{};
    c.request_id = 5151;
    c.action = cib::station_command::HOME;
    c.utime = cib::bus::EpochNowUs();
    bus->publish("CIB_COMMAND", &c);
  }
  const Out st = StatusUntil("2 bus command(s) refused", 5);
  EXPECT_NE(st.text.find("2 bus command(s) refused without the station's key"), std::string::npos) << st.text;
  EXPECT_NE(st.text.find("not homed"), std::string::npos) << "nothing homed: " << st.text;
  const Out estop = Shell("CIB_BUS_KEY_FILE=/nonexistent/bus.key " + std::string(CIB_CLI_PATH) + " stop --estop --url '" + url_ + "'");
  EXPECT_EQ(estop.rc, 0) << estop.text;
  EXPECT_NE(StatusUntil("faults 0x2", 5).text.find("faults 0x2"), std::string::npos) << "FAULT_ESTOP_COMMAND latched";
  std::remove(other.c_str());
}

// tools/scripts/acquire.py runs a whole (short) acquisition through cibd: status, home, run-block,
// the session's progress until cibd publishes its end. Needs python3 with the PyPI `lcm` module
// ($CIB_PYTHON picks the interpreter, e.g. a virtualenv's).
TEST_F(DaemonTest, AcquirePyRunsASessionByScript) {
  // $CIB_PYTHON, else the tree's .venv (tools/setup-debian.sh makes it), else python3.
  const char* py_env = std::getenv("CIB_PYTHON");
  const std::string venv = std::string(CIB_SOURCE_DIR) + "/.venv/bin/python";
  const std::string py = py_env && *py_env ? py_env : std::filesystem::exists(venv) ? venv : "python3";
  if (Shell(py + " -c 'import lcm'").rc != 0)
    GTEST_SKIP() << py << " cannot import the `lcm` module: run tools/setup-debian.sh (it installs "
                 << "tools/requirements.txt into .venv/), or set CIB_PYTHON";
  const std::string dir = "/tmp/cib_acquire_test_" + std::to_string(::getpid());
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  {
    FILE* f = std::fopen((dir + "/station.toml").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "[blocks]\nstops = 8\ncount = 1\n\n[output]\nfolder = \"%s/sessions\"\n\n[bus]\nurl = \"%s\"\n",
                 dir.c_str(), url_.c_str());
    std::fclose(f);
  }
  StartDaemon(dir + "/station.toml");
  const Out o = Shell(py + " " + CIB_SOURCE_DIR + "/tools/scripts/acquire.py --url '" + url_ +
                      "' --stops 8 --session-timeout 120 --gen-dir " + dir + "/gen");
  // The flow must reach the session's end; whether 8 stops adjust is the adjustment's business.
  EXPECT_TRUE(o.rc == 0 || o.rc == 1) << o.text;
  EXPECT_NE(o.text.find("homed at position"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("session started"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("jog refused: a session is running"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("session [ended] block -1 8/"), std::string::npos) << o.text;  // 8 good stops
  EXPECT_NE(o.text.find("session directory: " + dir + "/sessions/"), std::string::npos) << o.text;
  // After the session cibd has the link back and answers again.
  const Out s = StatusUntil("link ready", 20);
  EXPECT_NE(s.text.find("last session"), std::string::npos) << s.text;
  std::system(("rm -rf " + dir).c_str());
}

// A session started by RUN_BLOCK (published here directly, no Python): a run-block with the wrong
// n_stops is refused naming the field; during the session motion is refused; cibd publishes the
// session's end and takes the link back.
TEST_F(DaemonTest, RunBlockStartsASessionAndRefusesMotionMeanwhile) { RunBlock(false); }
TEST_F(DaemonTest, SigtermDuringASessionAbortsItResumably) { RunBlock(true); }

void DaemonTest::RunBlock(bool leave_early) {
  const std::string dir = "/tmp/cib_runblock_test_" + std::to_string(::getpid());
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  {
    FILE* f = std::fopen((dir + "/station.toml").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "[blocks]\nstops = 8\ncount = 1\n\n[output]\nfolder = \"%s/sessions\"\n\n[bus]\nurl = \"%s\"\n",
                 dir.c_str(), url_.c_str());
    std::fclose(f);
  }
  StartDaemon(dir + "/station.toml");
  const std::unique_ptr<lcm::LCM> bus = cib::bus::OpenBus(url_);
  lcm::LCM& lcm = *bus;
  struct Sink {
    std::vector<cib::command_result> results;
    std::vector<cib::session_state> states;
    void Result(const lcm::ReceiveBuffer*, const std::string&, const cib::command_result* r) { results.push_back(*r); }
    void State(const lcm::ReceiveBuffer*, const std::string&, const cib::session_state* s) { states.push_back(*s); }
  } sink;
  lcm.subscribe("CIB_COMMAND_RESULT", &Sink::Result, &sink);
  lcm.subscribe("CIB_SESSION", &Sink::State, &sink);
  auto run_block = [&](int64_t id, int n_stops) -> const cib::command_result* {
    cib::station_command c{};
    c.request_id = id;
    c.client = "daemon_test";
    c.action = cib::station_command::RUN_BLOCK;
    c.n_stops = static_cast<int16_t>(n_stops);
    c.mask = -1;
    const cib::station_command signed_c = cib::test::Signed(c);
    lcm.publish("CIB_COMMAND", &signed_c);
    for (int i = 0; i < 50; ++i) {
      lcm.handleTimeout(100);
      for (const auto& r : sink.results)
        if (r.request_id == id) return &r;
    }
    return nullptr;
  };
  const cib::command_result* wrong = run_block(4242, 30);
  ASSERT_NE(wrong, nullptr);
  EXPECT_NE(wrong->status, 0);
  EXPECT_EQ(wrong->field, "n_stops");
  const cib::command_result* ok = run_block(4243, 8);
  ASSERT_NE(ok, nullptr);
  ASSERT_EQ(ok->status, 0) << ok->message;

  const Out jog = Cib("jog 3");
  EXPECT_EQ(jog.rc, 1) << jog.text;
  EXPECT_NE(jog.text.find("jog refused: a session is running"), std::string::npos) << jog.text;  // cibd's answer
  const Out during = Cib("status");
  EXPECT_EQ(during.rc, 0) << during.text;
  EXPECT_NE(during.text.find("session running"), std::string::npos) << during.text;
  if (leave_early) {
    // SIGTERM aborts the session in a controlled way and waits for it; cibd then exits 0 and the
    // session directory stays, resumable (a second signal would leave at once, exit 1).
    ASSERT_EQ(::kill(pid_, SIGTERM), 0);
    int st = 0;
    pid_t r = 0;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(90);
    while ((r = ::waitpid(pid_, &st, WNOHANG)) == 0 && std::chrono::steady_clock::now() < until) ReadSome();
    while (ReadSomeMore()) {
    }
    ASSERT_EQ(r, pid_) << "cibd did not stop after SIGTERM: " << output_;
    pid_ = -1;
    EXPECT_NE(output_.find("stopping the running session"), std::string::npos) << output_;
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << output_;
    std::string session;
    for (const auto& e : std::filesystem::directory_iterator(dir + "/sessions")) session = e.path().string();
    ASSERT_FALSE(session.empty()) << "the session directory must stay for cib resume";
    EXPECT_NE(ReadFile(session + "/manifest.json").find("\"aborted\""), std::string::npos) << ReadFile(session + "/manifest.json");
    std::system(("rm -rf " + dir).c_str());
    return;
  }

  const cib::session_state* ended = nullptr;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!ended && std::chrono::steady_clock::now() < deadline) {
    lcm.handleTimeout(200);
    for (const auto& s : sink.states)
      if (s.state == "ended") ended = &s;
  }
  ASSERT_NE(ended, nullptr) << "no \"ended\" session_state within 120 s";
  EXPECT_EQ(ended->stops_done, 8) << ended->message;
  EXPECT_EQ(ended->session.rfind(dir + "/sessions/", 0), 0u) << ended->session;
  bool saw_block = false;
  for (const auto& s : sink.states) saw_block |= s.state == "block";
  EXPECT_TRUE(saw_block);
  // The session recorded its bus; `cib replay` decodes that log.
  const std::string log = ended->session + "/bus.lcmlog";
  EXPECT_TRUE(std::filesystem::exists(log)) << log;
  if (std::filesystem::exists(log)) {
    const Out rep = Shell(std::string(CIB_CLI_PATH) + " replay " + log);
    EXPECT_EQ(rep.rc, 0) << rep.text.substr(0, 2000);
    EXPECT_NE(rep.text.find("trigger_event: block 0 stop 7"), std::string::npos) << rep.text.substr(0, 4000);
    EXPECT_NE(rep.text.find("session_state:"), std::string::npos) << rep.text.substr(0, 2000);
  }
  const Out st = StatusUntil("link ready", 20);
  EXPECT_NE(st.text.find("last session"), std::string::npos) << st.text;
  std::system(("rm -rf " + dir).c_str());
}

// Sessions started through cibd and controlled from other processes with the real clients:
// `cib pause`, `cib continue`, `cib abort`, `cib stop --estop`. One block of 8 stops, the emulator
// at real speed (a stop takes about a second).
class SessionControlTest : public DaemonTest {
 protected:
  void StartSession() {
    dir_ = "/tmp/cib_control_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::system(("rm -rf " + dir_ + " && mkdir -p " + dir_).c_str());
    {
      FILE* f = std::fopen((dir_ + "/station.toml").c_str(), "w");
      ASSERT_NE(f, nullptr);
      std::fprintf(f, "[blocks]\nstops = 8\ncount = 1\n\n[output]\nfolder = \"%s/sessions\"\n\n[bus]\nurl = \"%s\"\n",
                   dir_.c_str(), url_.c_str());
      std::fclose(f);
    }
    ASSERT_NO_FATAL_FAILURE(StartDaemon(dir_ + "/station.toml"));
    lcm_ = cib::bus::OpenBus(url_);
    lcm_->subscribe("CIB_SESSION", &SessionControlTest::OnState, this);
    cib::station_command c{};
    c.request_id = 77;
    c.client = "daemon_test";
    c.action = cib::station_command::RUN_BLOCK;
    c.n_stops = 8;
    c.mask = -1;
    const cib::station_command signed_c = cib::test::Signed(c);
    lcm_->publish("CIB_COMMAND", &signed_c);
    // The session's directory comes with its first state.
    ASSERT_TRUE(WaitState([](const cib::session_state&) { return true; }, 30)) << "no session_state: " << output_;
    session_ = states_.front().session;
  }
  void TearDown() override {
    DaemonTest::TearDown();
    if (!HasFailure() && !dir_.empty()) std::system(("rm -rf " + dir_).c_str());
  }
  void OnState(const lcm::ReceiveBuffer*, const std::string&, const cib::session_state* s) { states_.push_back(*s); }
  // Handles the bus until a state satisfies pred (true) or the time is up (false).
  template <typename Pred>
  bool WaitState(Pred pred, int seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    size_t seen = 0;
    while (true) {
      for (; seen < states_.size(); ++seen)
        if (pred(states_[seen])) return true;
      if (std::chrono::steady_clock::now() > deadline) return false;
      lcm_->handleTimeout(100);
      ReadSome();
    }
  }
  const cib::session_state* Ended() {
    for (const auto& s : states_)
      if (s.state == "ended") return &s;
    return nullptr;
  }
  // Waits until the session stored at least n frames.
  bool FramesAtLeast(size_t n, int seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (FrameStops(session_).size() < n && std::chrono::steady_clock::now() < deadline) {
      lcm_->handleTimeout(100);
      ReadSome();
    }
    return FrameStops(session_).size() >= n;
  }

  std::string dir_, session_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::vector<cib::session_state> states_;
};

TEST_F(SessionControlTest, PausedMidBlockHoldsAndResumedCompletesEveryStopOnce) {
  ASSERT_NO_FATAL_FAILURE(StartSession());
  const Out refused = Cib("continue");  // nothing to continue yet
  EXPECT_EQ(refused.rc, 1) << refused.text;
  EXPECT_NE(refused.text.find("not paused"), std::string::npos) << refused.text;
  ASSERT_TRUE(FramesAtLeast(2, 120)) << output_;
  const Out p = Cib("pause");
  ASSERT_EQ(p.rc, 0) << p.text;
  ASSERT_TRUE(WaitState([](const cib::session_state& s) { return s.state == "paused" || s.state == "ended"; }, 60));
  ASSERT_EQ(Ended(), nullptr) << "the session ended before it paused";
  // While it holds, no stop is taken.
  const size_t held = FrameStops(session_).size();
  EXPECT_LT(held, 8u);
  const Out st = Cib("status");
  EXPECT_NE(st.text.find("session paused"), std::string::npos) << st.text;
  for (int i = 0; i < 20; ++i) lcm_->handleTimeout(100);
  EXPECT_EQ(FrameStops(session_).size(), held) << "frames stored while paused";
  const Out c = Cib("continue");
  ASSERT_EQ(c.rc, 0) << c.text;
  ASSERT_TRUE(WaitState([](const cib::session_state& s) { return s.state == "ended"; }, 180)) << output_;
  EXPECT_EQ(Ended()->stops_done, 8) << Ended()->message;
  // Every stop once: eight records, eight different stops.
  const auto stops = FrameStops(session_);
  EXPECT_EQ(stops.size(), 8u);
  EXPECT_EQ((std::set<std::pair<int, int>>(stops.begin(), stops.end()).size()), 8u);
  EXPECT_NE(ReadFile(session_ + "/events.jsonl").find("\"paused\""), std::string::npos);
}

TEST_F(SessionControlTest, AbortedLeavesAResumableSessionWhoseResumeCompletes) {
  ASSERT_NO_FATAL_FAILURE(StartSession());
  ASSERT_TRUE(FramesAtLeast(2, 120)) << output_;
  const Out a = Cib("abort");
  ASSERT_EQ(a.rc, 0) << a.text;
  ASSERT_TRUE(WaitState([](const cib::session_state& s) { return s.state == "ended"; }, 120)) << output_;
  const cib::session_state* ended = Ended();
  EXPECT_NE(ended->message.find("aborted by the operator"), std::string::npos) << ended->message;
  EXPECT_NE(ended->message.find("cib resume"), std::string::npos) << ended->message;
  EXPECT_NE(ReadFile(session_ + "/manifest.json").find("\"aborted\""), std::string::npos);
  const size_t before = FrameStops(session_).size();
  ASSERT_LT(before, 8u) << "the session completed before the abort took effect";
  // cibd has its link back; the session is continued by `cib resume`, shooting only what is missing.
  StatusUntil("link ready", 20);
  const Out r = Shell(std::string(CIB_CLI_PATH) + " resume " + session_ + " --emulator --emulator-program " +
                      CIB_EMULATOR_PATH + " --emulator-arg=--start-position=12000 --yes --no-bus --no-progress");
  // Whether 8 stops of one block adjust is the adjustment's business (exit 0 or 1); every stop is taken.
  EXPECT_TRUE(r.rc == 0 || r.rc == 1) << r.text;
  EXPECT_NE(ReadFile(session_ + "/report.txt").find("stops with a usable frame: 8"), std::string::npos)
      << ReadFile(session_ + "/report.txt");
  const auto stops = FrameStops(session_);
  EXPECT_EQ((std::set<std::pair<int, int>>(stops.begin(), stops.end()).size()), 8u);
  EXPECT_LE(stops.size(), 9u);  // at most the frame in flight at the abort is stored twice
}

TEST_F(SessionControlTest, EmergencyStopEndsTheSessionWithItsFault) {
  ASSERT_NO_FATAL_FAILURE(StartSession());
  ASSERT_TRUE(FramesAtLeast(1, 120)) << output_;
  const Out e = Cib("stop --estop");
  ASSERT_EQ(e.rc, 0) << e.text;
  ASSERT_TRUE(WaitState([](const cib::session_state& s) { return s.state == "ended"; }, 60)) << output_;
  EXPECT_NE(Ended()->message.find("FAULT_ESTOP_COMMAND"), std::string::npos) << Ended()->message;
  const std::string events = ReadFile(session_ + "/events.jsonl");
  EXPECT_NE(events.find("\"emergency_stop\""), std::string::npos) << events;
  EXPECT_NE(events.find("FAULT_ESTOP_COMMAND"), std::string::npos) << events;  // the firmware's fault, recorded
  // Without a session, pause is refused by state.
  StatusUntil("link ready", 20);
  const Out p = Cib("pause");
  EXPECT_EQ(p.rc, 1) << p.text;
  EXPECT_NE(p.text.find("no session is running"), std::string::npos) << p.text;
}

// Without a usable station port cibd stays up and says why in STATUS and in refusals; a config that
// names /dev/ttyS0 (the console on these machines) is refused before anything is opened.
TEST_F(DaemonTest, NoStationPortIsReportedNotFatal) {
  const std::string cfg = "/tmp/cib_noport_test_" + std::to_string(::getpid()) + ".toml";
  auto write = [&](const std::string& port) {
    FILE* f = std::fopen(cfg.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "[station]\nport = \"%s\"\n", port.c_str());
    std::fclose(f);
  };
  write("/dev/ttyS0");
  const Out console = Shell(std::string(CIBD_PATH) + " --config " + cfg + " --url '" + url_ + "'");
  EXPECT_EQ(console.rc, 2) << console.text;
  EXPECT_NE(console.text.find("station.port"), std::string::npos) << console.text;

  write("/tmp/cib-no-such-port");
  ASSERT_NO_FATAL_FAILURE(StartDaemon(cfg, /*emulator=*/false));
  const Out s = StatusUntil("no-such-port", 10);
  EXPECT_EQ(s.rc, 0) << s.text;
  EXPECT_NE(s.text.find("link closed ("), std::string::npos) << s.text;
  EXPECT_NE(s.text.find("cib-no-such-port"), std::string::npos) << s.text;
  const Out h = Cib("home");
  EXPECT_EQ(h.rc, 1) << h.text;
  EXPECT_NE(h.text.find("home refused: the link to the station is closed ("), std::string::npos) << h.text;
  std::remove(cfg.c_str());
}

}  // namespace
