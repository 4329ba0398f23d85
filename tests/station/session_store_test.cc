// The session directory: incremental, atomic, and readable after a crash at any point.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "session_store.h"

namespace cib::station {
namespace {
namespace fs = std::filesystem;

class SessionStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("cib_session_test_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  static SessionPlan Plan() {
    SessionPlan p;
    p.stops = {{0, 9600, 19200}, {0, 9600, 19200}};
    return p;
  }
  static FrameRecord Frame(int block, int stop) {
    FrameRecord r;
    r.block = block;
    r.stop = stop;
    r.position = stop * 9600;
    r.alpha_deg = stop * 12.0;
    r.alpha_sigma_deg = 0.00036;
    r.image_id = std::string(block ? "II-" : "I-") + std::to_string(stop);
    return r;
  }
  fs::path root_;
};

TEST_F(SessionStoreTest, FramesAreReadBackAndTheNextStopIsKnown) {
  SessionStore s = SessionStore::Create(root_.string(), "s1", Plan(), "[blocks]\nstops = 3\n");
  s.StoreFrame(Frame(0, 0), {1, 2, 3}, "png");
  s.StoreFrame(Frame(0, 1), {4, 5}, "png");
  s.SetState("block");
  const SessionState st = SessionStore::Load(s.dir());
  EXPECT_EQ(st.id, "s1");
  EXPECT_EQ(st.state, "block");
  ASSERT_EQ(st.frames.size(), 2u);
  EXPECT_EQ(st.frames[1].image_id, "I-1");
  EXPECT_DOUBLE_EQ(st.frames[1].alpha_deg, 12.0);
  EXPECT_TRUE(fs::exists(fs::path(s.dir()) / st.frames[1].file));
  int block, stop;
  ASSERT_TRUE(st.NextStop(&block, &stop));
  EXPECT_EQ(block, 0);
  EXPECT_EQ(stop, 2);
  EXPECT_TRUE(st.warnings.empty());
  // No temporary file is left behind.
  for (const auto& e : fs::recursive_directory_iterator(s.dir())) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

TEST_F(SessionStoreTest, ACrashDuringAnAppendLosesOnlyThatRecord) {
  SessionStore s = SessionStore::Create(root_.string(), "s2", Plan(), "");
  s.StoreFrame(Frame(0, 0), {1}, "png");
  s.StoreFrame(Frame(0, 1), {1}, "png");
  // The process died half-way through writing the third record.
  std::ofstream(fs::path(s.dir()) / "frames.jsonl", std::ios::app) << "{\"block\":0,\"stop\":2,\"att";
  const SessionState st = SessionStore::Load(s.dir());
  ASSERT_EQ(st.frames.size(), 2u);
  ASSERT_EQ(st.warnings.size(), 1u);
  EXPECT_NE(st.warnings[0].find("partial last record ignored"), std::string::npos);
  int block, stop;
  ASSERT_TRUE(st.NextStop(&block, &stop));
  EXPECT_EQ(stop, 2);
  // Resuming cuts the partial line off, so that the next records are not appended to it.
  SessionStore again = SessionStore::OpenForAppend(s.dir());
  again.StoreFrame(Frame(0, 2), {1}, "png");
  const SessionState resumed = SessionStore::Load(s.dir());
  EXPECT_EQ(resumed.frames.size(), 3u);
  EXPECT_TRUE(resumed.warnings.empty());
  ASSERT_TRUE(resumed.NextStop(&block, &stop));
  EXPECT_EQ(block, 1);  // block I is complete: resume at block II, stop 0
  EXPECT_EQ(stop, 0);
}

TEST_F(SessionStoreTest, ADamagedRecordInTheMiddleIsAnErrorNotSilentlySkipped) {
  SessionStore s = SessionStore::Create(root_.string(), "s2b", Plan(), "");
  s.StoreFrame(Frame(0, 0), {1}, "png");
  std::ofstream(fs::path(s.dir()) / "frames.jsonl", std::ios::app) << "garbage\n";
  s.StoreFrame(Frame(0, 1), {1}, "png");
  EXPECT_THROW(SessionStore::Load(s.dir()), SessionError);
}

TEST_F(SessionStoreTest, ARecordWhoseImageIsMissingIsIgnoredWithAWarning) {
  SessionStore s = SessionStore::Create(root_.string(), "s3", Plan(), "");
  s.StoreFrame(Frame(1, 0), {1}, "png");
  fs::remove(fs::path(s.dir()) / "frames" / "II-0.png");
  const SessionState st = SessionStore::Load(s.dir());
  EXPECT_TRUE(st.frames.empty());
  ASSERT_EQ(st.warnings.size(), 1u);
  EXPECT_NE(st.warnings[0].find("is missing"), std::string::npos);
}

TEST_F(SessionStoreTest, ReShotStopsKeepEveryAttemptAndUseTheLast) {
  SessionStore s = SessionStore::Create(root_.string(), "s4", Plan(), "");
  FrameRecord a = Frame(0, 0);
  s.StoreFrame(a, {1}, "png");
  a.attempt = 1;
  s.StoreFrame(a, {2}, "png");
  const SessionState st = SessionStore::Load(s.dir());
  ASSERT_EQ(st.frames.size(), 2u);
  EXPECT_NE(st.frames[0].file, st.frames[1].file);
  EXPECT_EQ(st.FrameOf(0, 0)->attempt, 1);
}

TEST_F(SessionStoreTest, ACamerasOwnFilesAreKeptByteForByteAndListed) {
  SessionStore s = SessionStore::Create(root_.string(), "s7", Plan(), "");
  FrameRecord r = Frame(0, 1);
  r.metadata = {{"camera", "Nikon DSC D750"}};
  const std::vector<uint8_t> jpeg = {0xff, 0xd8, 0x00, 0xff, 0xd9}, raw = {1, 2, 3, 4};
  const FrameRecord stored = s.StoreFrame(r, {FrameFile{"jpg", jpeg, true}, FrameFile{"nef", raw, true}});
  EXPECT_EQ(stored.file, "frames/I-1.jpg");
  const SessionState st = SessionStore::Load(s.dir());
  ASSERT_EQ(st.frames.size(), 1u);
  EXPECT_EQ(st.frames[0].file, "frames/I-1.jpg");
  EXPECT_EQ(st.frames[0].originals, (std::vector<std::string>{"frames/I-1.jpg", "frames/I-1.nef"}));
  EXPECT_EQ(st.frames[0].metadata.value("camera", ""), "Nikon DSC D750");
  auto bytes = [&](const std::string& f) {
    std::ifstream in(fs::path(s.dir()) / f, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(bytes("frames/I-1.jpg"), jpeg);
  EXPECT_EQ(bytes("frames/I-1.nef"), raw);
}

TEST_F(SessionStoreTest, CreatingOverAnExistingSessionIsRefused) {
  SessionStore::Create(root_.string(), "s5", Plan(), "");
  EXPECT_THROW(SessionStore::Create(root_.string(), "s5", Plan(), ""), SessionError);
  EXPECT_THROW(SessionStore::OpenForAppend((root_ / "nope").string()), SessionError);
  EXPECT_THROW(SessionStore::Load((root_ / "nope").string()), SessionError);
}

TEST_F(SessionStoreTest, ProjectAndResultsAreReplacedWhole) {
  SessionStore s = SessionStore::Create(root_.string(), "s6", Plan(), "");
  s.WriteProject({{"format", "cib-project/1"}, {"observations", nlohmann::json::array()}});
  s.WriteProject({{"format", "cib-project/1"}, {"observations", {1, 2}}});
  s.WriteResult("I", {{"format", "cib-result/1"}});
  std::ifstream p(fs::path(s.dir()) / "project.json");
  const auto j = nlohmann::json::parse(p);
  EXPECT_EQ(j["observations"].size(), 2u);
  EXPECT_TRUE(fs::exists(fs::path(s.dir()) / "results" / "I.json"));
  s.RecordEvent("flagged", {{"block", 0}, {"stop", 3}, {"reason", "no frame after 3 re-shoots"}});
  std::ifstream e(fs::path(s.dir()) / "events.jsonl");
  std::string line;
  std::getline(e, line);
  EXPECT_EQ(nlohmann::json::parse(line)["kind"], "flagged");
}

// A session id is one name inside the sessions folder: `--session ../../escape` made a folder outside.
TEST_F(SessionStoreTest, SessionIdsCannotLeaveTheSessionsFolder) {
  for (const std::string& id : std::vector<std::string>{"../../escape", "a/b", "..", ".", ".hidden", "", "x y", std::string(101, 'x')}) {
    EXPECT_NE(SessionIdProblem(id), "") << id;
    EXPECT_THROW(SessionStore::Create(root_.string(), id, Plan(), ""), SessionError) << id;
  }
  EXPECT_FALSE(fs::exists(root_.parent_path() / "escape"));
  for (const std::string id : {"20261218-101500", "site_A.2", "x"}) EXPECT_EQ(SessionIdProblem(id), "") << id;
}

// The report's counts come from the folder: frames whose file exists, stops among them, events by kind.
TEST_F(SessionStoreTest, CountSessionCountsWhatIsOnDisk) {
  SessionStore s = SessionStore::Create(root_.string(), "s7", Plan(), "");
  s.StoreFrame(Frame(0, 0), {1, 2, 3}, "png");
  s.StoreFrame(Frame(0, 1), {1, 2, 3}, "png");
  FrameRecord again = Frame(0, 1);
  again.attempt = 1;
  s.StoreFrame(again, {1, 2, 3}, "png");
  s.StoreFrame(Frame(1, 2), {1, 2, 3}, "png");
  fs::remove(fs::path(s.dir()) / "frames" / "II-2.png");  // a record whose frame is gone does not count
  s.RecordEvent("reshoot", {{"block", 0}, {"stop", 1}});
  s.RecordEvent("reshoot", {{"block", 0}, {"stop", 2}});
  s.RecordEvent("orphan_frame", {{"file", "frames/orphan-3.png"}});
  const SessionCounts c = CountSession(s.dir());
  EXPECT_EQ(c.frames, 3);
  EXPECT_EQ(c.stops_with_frame, 2);
  EXPECT_EQ(c.stops_planned, 6);
  EXPECT_EQ(c.Events("reshoot"), 2);
  EXPECT_EQ(c.Events("orphan_frame"), 1);
  EXPECT_EQ(c.Events("flagged"), 0);
}

}  // namespace
}  // namespace cib::station
