// The operator's page's interface (host/web) with a stand-in for the daemon: every refusal the issue
// names — no token, a wrong token, a POST without the header, path traversal (.., encoded slashes,
// a symlink out of the session), an oversize body, the viewers' cap — and a foreign Host; commands
// through the bus's range check to the daemon; the live stream fed from the LCM bus.
#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "bus/bus_socket.h"
#include "cib/session_state.hpp"
#include "support/bus_support.h"
#include "web/session_files.h"
#include "web/web_server.h"

extern "C" {
#include "cib/codes.h"
}

namespace fs = std::filesystem;
using namespace cib::web;
using nlohmann::json;

namespace {

const std::string kToken = "0123456789abcdef0123456789abcdef";

class WebTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("cib-web-test-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "sessions" / "s1" / "plots" / "I");
    std::ofstream(root_ / "sessions" / "s1" / "manifest.json") << R"({"state": "aborted"})";
    std::ofstream(root_ / "sessions" / "s1" / "report.txt") << "the report\n";
    std::ofstream(root_ / "sessions" / "s1" / "plots" / "I" / "point_sigma.svg") << "<svg/>";
    std::ofstream(root_ / "secret.txt") << "SECRET\n";
    fs::create_symlink(root_ / "secret.txt", root_ / "sessions" / "s1" / "link.txt");
    url_ = cib::test::UniqueBusUrl(static_cast<int>(std::hash<std::string>()(root_.string()) % 1000));
  }
  void TearDown() override {
    server_.reset();
    fs::remove_all(root_);
  }
  void Start(const std::string& address = "127.0.0.1", int max_viewers = 4) {
    WebOptions o;
    o.address = address;
    o.port = 0;
    o.token = kToken;
    o.sessions_dir = (root_ / "sessions").string();
    o.lcm_url = url_;
    o.max_viewers = max_viewers;
    o.max_body_bytes = 1024;
    WebBackend b;
    b.command = [this](const cib::station_command& c, WebBackend::Reply r) {
      commands_.push_back(c);
      r(c.action == cib::station_command::HOME ? CIB_ERR_BUSY : CIB_OK, "", "answer to " + std::to_string(c.action));
    };
    b.station = [] { return json{{"line", "a station"}}; };
    b.stops_per_block = [] { return 12; };
    server_ = std::make_unique<WebServer>(o, b);
  }
  httplib::Client Client() {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(5, 0);
    return c;
  }
  httplib::Headers Token(const std::string& t = kToken) { return {{"X-CIB-Token", t}}; }

  fs::path root_;
  std::string url_;
  std::unique_ptr<WebServer> server_;
  std::vector<cib::station_command> commands_;
};

std::string Error(const httplib::Result& r) {
  const json j = json::parse(r->body, nullptr, false);
  return j.is_object() ? j.value("error", j.value("message", "")) : r->body;
}

}  // namespace

TEST_F(WebTest, PostsNeedTheTokenInTheirHeader) {
  Start();
  auto c = Client();
  auto none = c.Post("/api/pause", "{}", "application/json");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_NE(Error(none).find("X-CIB-Token header is missing"), std::string::npos) << none->body;
  // The token in the query does not do for a POST: a form of another site could put it there.
  auto query = c.Post(("/api/pause?token=" + kToken).c_str(), "{}", "application/json");
  EXPECT_EQ(query->status, 401);
  auto wrong = c.Post("/api/pause", Token("ffffffffffffffffffffffffffffffff"), "{}", "application/json");
  EXPECT_EQ(wrong->status, 403);
  EXPECT_EQ(Error(wrong), "wrong token");
  EXPECT_TRUE(commands_.empty()) << "nothing reached the daemon";
  auto ok = c.Post("/api/pause", Token(), "{}", "application/json");
  EXPECT_EQ(ok->status, 200) << ok->body;
  ASSERT_EQ(commands_.size(), 1u);
  EXPECT_EQ(commands_[0].action, cib::station_command::PAUSE);
  EXPECT_EQ(server_->stats().refused, 3u);
}

TEST_F(WebTest, OnTheNetworkEveryRequestNeedsTheToken) {
  Start("0.0.0.0");  // listening beyond loopback (the test still connects through 127.0.0.1)
  auto c = Client();
  auto page = c.Get("/");
  EXPECT_EQ(page->status, 401);
  EXPECT_EQ(page->body.find(kToken), std::string::npos) << "the page (with its token) is not given away";
  EXPECT_EQ(c.Get("/api/status")->status, 401);
  EXPECT_EQ(c.Get("/sessions/s1/report.txt")->status, 401);
  EXPECT_EQ(c.Get("/api/status?token=wrong")->status, 403);
  EXPECT_EQ(c.Get(("/api/status?token=" + kToken).c_str())->status, 200);
  EXPECT_EQ(c.Get("/api/status", Token())->status, 200);
  auto with = c.Get(("/?token=" + kToken).c_str());
  EXPECT_EQ(with->status, 200);
  EXPECT_NE(with->body.find(kToken), std::string::npos) << "the page carries the token for its POSTs";
}

TEST_F(WebTest, OnLoopbackAForeignHostIsRefused) {
  Start();
  auto c = Client();
  EXPECT_EQ(c.Get("/api/status")->status, 200);  // Host: 127.0.0.1:PORT
  auto rebound = c.Get("/", {{"Host", "evil.example:8080"}});
  EXPECT_EQ(rebound->status, 403);
  EXPECT_NE(Error(rebound).find("is not this station"), std::string::npos) << rebound->body;
  EXPECT_EQ(c.Get("/api/status", {{"Host", "localhost:8080"}})->status, 200);
}

TEST_F(WebTest, DownloadsCannotLeaveTheSessionFolders) {
  Start();
  auto c = Client();
  auto report = c.Get("/sessions/s1/report.txt");
  ASSERT_EQ(report->status, 200);
  EXPECT_EQ(report->body, "the report\n");
  EXPECT_EQ(c.Get("/sessions/s1/plots/I/point_sigma.svg")->get_header_value("Content-Type"), "image/svg+xml");
  for (const char* evil : {"/sessions/s1/../../secret.txt", "/sessions/s1/plots/../../../secret.txt",
                           "/sessions/s1/..%2F..%2Fsecret.txt", "/sessions/s1/%2e%2e/%2e%2e/secret.txt",
                           "/sessions/..%2Fsecret.txt/x", "/sessions/s1/plots%5C..%5C..%5Csecret.txt",
                           "/sessions/s1/link.txt", "/sessions/s1/report.txt%00.png", "/sessions/../secret.txt",
                           "/sessions/s1/.hidden"}) {
    auto r = c.Get(evil);
    ASSERT_TRUE(r) << evil;
    EXPECT_GE(r->status, 400) << evil;
    EXPECT_EQ(r->body.find("SECRET"), std::string::npos) << evil;
  }
  EXPECT_EQ(c.Get("/sessions/s1/link.txt")->status, 403) << "a symlink out of the session";
  EXPECT_EQ(c.Get("/sessions/nosuch/report.txt")->status, 404);
}

TEST_F(WebTest, AnOversizeBodyIsRefused) {
  Start();
  auto c = Client();
  const std::string big = "{\"angle_deg\": 1, \"pad\": \"" + std::string(4000, 'x') + "\"}";
  auto r = c.Post("/api/jog", Token(), big, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_TRUE(commands_.empty());
}

TEST_F(WebTest, CommandsGoThroughTheBussRangeCheckToTheDaemon) {
  Start();
  auto c = Client();
  auto far = c.Post("/api/jog", Token(), R"({"angle_deg": 400})", "application/json");
  EXPECT_EQ(far->status, 400);
  EXPECT_EQ(json::parse(far->body)["field"], "angle_deg") << far->body;
  EXPECT_EQ(c.Post("/api/jog", Token(), R"({"angle": 4})", "application/json")->status, 400) << "unknown field";
  EXPECT_EQ(c.Post("/api/jog", Token(), "not json", "application/json")->status, 400);
  EXPECT_EQ(c.Post("/api/fly", Token(), "{}", "application/json")->status, 404);
  EXPECT_TRUE(commands_.empty());
  auto jog = c.Post("/api/jog", Token(), R"({"angle_deg": -2.5, "relative": true})", "application/json");
  EXPECT_EQ(jog->status, 200) << jog->body;
  auto start = c.Post("/api/start", Token(), "{}", "application/json");
  EXPECT_EQ(start->status, 200);
  auto home = c.Post("/api/home", Token(), "{}", "application/json");
  EXPECT_EQ(home->status, 409) << "refused by the daemon's state";
  EXPECT_EQ(json::parse(home->body)["code"], "ERR_BUSY");
  ASSERT_EQ(commands_.size(), 3u);
  EXPECT_DOUBLE_EQ(commands_[0].angle_deg, -2.5);
  EXPECT_EQ(commands_[0].relative, 1);
  EXPECT_EQ(commands_[1].action, cib::station_command::RUN_BLOCK);
  EXPECT_EQ(commands_[1].n_stops, 12) << "the station's plan";
  EXPECT_EQ(commands_[1].operator_turn, 1) << "the page's sessions wait for the operator's turn";
  auto resume = c.Post("/api/resume", Token(), R"({"session": "../s1"})", "application/json");
  EXPECT_EQ(resume->status, 400);
  EXPECT_EQ(json::parse(resume->body)["field"], "session");
}

TEST_F(WebTest, TheLiveStreamIsFedFromTheBusAndCappedWithAClearRefusal) {
  CIB_REQUIRE_MULTICAST(url_);
  Start("127.0.0.1", 2);
  std::atomic<bool> stop{false};
  std::atomic<int> sessions_heard{0};
  std::vector<std::thread> viewers;
  for (int i = 0; i < 2; ++i)
    viewers.emplace_back([&] {
      auto c = Client();
      c.Get("/events", [&](const char* data, size_t n) {
        if (std::string(data, n).find("event: session") != std::string::npos) sessions_heard++;
        return !stop;
      });
    });
  for (int i = 0; i < 50 && server_->stats().viewers < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(server_->stats().viewers, 2u);
  auto c = Client();
  auto third = c.Get("/events");
  ASSERT_TRUE(third);
  EXPECT_EQ(third->status, 503);
  EXPECT_NE(Error(third).find("too many live viewers (2)"), std::string::npos) << third->body;
  EXPECT_EQ(server_->stats().viewers_refused, 1u);
  // A session state published on the bus reaches both streams.
  auto bus = cib::bus::OpenBus(url_);
  cib::session_state s{};
  s.session = "sessions/s1";
  s.state = "block";
  for (int i = 0; i < 40 && sessions_heard < 2; ++i) {
    bus->publish("CIB_SESSION", &s);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_GE(sessions_heard, 2);
  auto status = json::parse(c.Get("/api/status")->body);
  EXPECT_EQ(status["session"]["phase"], "block");
  stop = true;
  bus->publish("CIB_SESSION", &s);  // each stream notices its reader is done at the next write
  server_->Stop();
  for (auto& t : viewers) t.join();
}

TEST(SessionFiles, ResolvesPlainNamesAndRefusesTheRest) {
  const fs::path root = fs::temp_directory_path() / ("cib-files-" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "a" / "results");
  std::ofstream(root / "a" / "manifest.json") << "{}";
  std::ofstream(root / "a" / "results" / "I.json") << "{}";
  EXPECT_TRUE(ResolveSessionFile(root.string(), "a", "results/I.json").ok);
  EXPECT_EQ(ResolveSessionFile(root.string(), "a", "results//I.json").http_status, 400);
  EXPECT_EQ(ResolveSessionFile(root.string(), "a", "results/").http_status, 400);
  EXPECT_EQ(ResolveSessionFile(root.string(), ".", "manifest.json").http_status, 400);
  EXPECT_EQ(ResolveSessionFile(root.string(), "a", "results").http_status, 404) << "a folder is not a file";
  EXPECT_TRUE(HasEncodedSeparator("/x/%2F"));
  EXPECT_TRUE(HasEncodedSeparator("/x/%5c"));
  EXPECT_FALSE(HasEncodedSeparator("/x/a%20b"));
  const json list = ListSessions(root.string());
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["files"], json::array({"manifest.json", "results/I.json"}));
  fs::remove_all(root);
}
