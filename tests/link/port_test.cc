// Choosing the station's port: ptys go to termios, USB ports (by vid/pid/serial) to libserialport,
// everything else is refused with a message naming the port. Nothing here opens /dev/ttyS*: the
// refusal of /dev/ttyS0 is decided from its name before any file operation.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cib/codes.h"
#include "open_port.h"
#include "port_list.h"
#include "serialport_port.h"
#include "termios_port.h"

namespace fs = std::filesystem;
using namespace cib::link;

namespace {

// A temporary folder with a fake /sys/class/tty and /dev: one USB adapter (two ports share it),
// one on-board UART without USB.
class FakeTree : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cib_port_test_XXXXXX";
    root_ = mkdtemp(tmpl);
    sys_ = root_ / "sys/class/tty";
    dev_ = root_ / "dev";
    fs::create_directories(sys_);
    fs::create_directories(dev_);
    AddUsb("ttyACM0", "1-1", "0483", "5740", "CIB0001", "STMicroelectronics", "CIB Station");
    AddUsb("ttyUSB0", "1-2", "0403", "6001", "FT12345", "FTDI", "FT232R USB UART");
    // An on-board UART: a device, but no USB parent.
    const fs::path dev = root_ / "sys/devices/platform/serial/tty/ttyAMA0";
    fs::create_directories(dev);
    fs::create_directories(sys_ / "ttyAMA0");
    fs::create_directory_symlink(dev, sys_ / "ttyAMA0" / "device");
    std::ofstream(dev_ / "ttyAMA0") << "";
    // A virtual console: no device link at all.
    fs::create_directories(sys_ / "tty1");
  }
  void TearDown() override { fs::remove_all(root_); }

  void AddUsb(const std::string& tty, const std::string& usb, const std::string& vid, const std::string& pid,
              const std::string& serial, const std::string& mfr, const std::string& product) {
    const fs::path udev = root_ / "sys/devices/pci0000:00/usb1" / usb;
    const fs::path iface = udev / (usb + ":1.0");
    fs::create_directories(iface / "tty" / tty);
    std::ofstream(udev / "idVendor") << vid << "\n";
    std::ofstream(udev / "idProduct") << pid << "\n";
    std::ofstream(udev / "serial") << serial << "\n";
    std::ofstream(udev / "manufacturer") << mfr << "\n";
    std::ofstream(udev / "product") << product << "\n";
    fs::create_directories(sys_ / tty);
    fs::create_directory_symlink(iface, sys_ / tty / "device");
    std::ofstream(dev_ / tty) << "";
  }
  PortSelector Sel() const {
    PortSelector s;
    s.sys_class_tty = sys_.string();
    s.dev_dir = dev_.string();
    return s;
  }

  fs::path root_, sys_, dev_;
};

TEST_F(FakeTree, ListsUsbPortsWithIdsSerialAndDescription) {
  const auto ports = ListPorts(sys_.string(), dev_.string());
  ASSERT_EQ(ports.size(), 3u) << "virtual consoles have no device and are not listed";
  EXPECT_EQ(ports[0].path, (dev_ / "ttyACM0").string());
  EXPECT_TRUE(ports[0].usb);
  EXPECT_EQ(ports[0].usb_vid, 0x0483);
  EXPECT_EQ(ports[0].usb_pid, 0x5740);
  EXPECT_EQ(ports[0].serial, "CIB0001");
  EXPECT_EQ(ports[0].description, "CIB Station");
  EXPECT_NE(Describe(ports[0]).find("0483:5740 serial=CIB0001"), std::string::npos) << Describe(ports[0]);
  EXPECT_FALSE(ports[1].usb) << ports[1].path;  // ttyAMA0
  EXPECT_EQ(ports[2].usb_vid, 0x0403);
}

TEST_F(FakeTree, PicksTheStationByVidPidOrSerial) {
  PortSelector s = Sel();
  s.usb_vid = 0x0483;
  s.usb_pid = 0x5740;
  EXPECT_EQ(ChooseStationPort(s), (dev_ / "ttyACM0").string());
  s = Sel();
  s.serial = "FT12345";
  EXPECT_EQ(ChooseStationPort(s), (dev_ / "ttyUSB0").string());
}

TEST_F(FakeTree, AfterAReplugUnderANewNameTheStationIsFoundAgainByItsIds) {
  PortSelector s = Sel();
  s.usb_vid = 0x0483;
  s.usb_pid = 0x5740;
  s.serial = "CIB0001";
  EXPECT_EQ(ChooseStationPort(s), (dev_ / "ttyACM0").string());
  // Unplugged: the tty goes away, and the station is not found (the link keeps retrying).
  fs::remove_all(sys_ / "ttyACM0");
  fs::remove(dev_ / "ttyACM0");
  EXPECT_THROW(ChooseStationPort(s), PortError);
  // Plugged in again, the kernel names it ttyACM1: the same ids find it.
  AddUsb("ttyACM1", "1-3", "0483", "5740", "CIB0001", "STMicroelectronics", "CIB Station");
  EXPECT_EQ(ChooseStationPort(s), (dev_ / "ttyACM1").string());
}

TEST_F(FakeTree, AmbiguousOrMissingStationIsAnErrorListingThePorts) {
  try {
    ChooseStationPort(Sel());
    FAIL() << "two USB ports and no ids: must not guess";
  } catch (const PortError& e) {
    EXPECT_EQ(e.code(), CIB_LINK_CLOSED);
    EXPECT_NE(std::string(e.what()).find("several"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ttyACM0"), std::string::npos) << e.what();
  }
  PortSelector s = Sel();
  s.usb_vid = 0x1234;
  try {
    ChooseStationPort(s);
    FAIL();
  } catch (const PortError& e) {
    EXPECT_NE(std::string(e.what()).find("no USB serial port matches"), std::string::npos) << e.what();
  }
}

TEST_F(FakeTree, ExplicitPathMustBeUsbOrPty) {
  PortSelector s = Sel();
  s.path = (dev_ / "ttyACM0").string();
  EXPECT_EQ(CheckPort(s.path, s).kind, PortKind::kUsb);
  EXPECT_EQ(ChooseStationPort(s), s.path);
  s.path = (dev_ / "ttyAMA0").string();
  const PortCheck c = CheckPort(s.path, s);
  EXPECT_EQ(c.kind, PortKind::kRefused);
  EXPECT_NE(c.reason.find("ttyAMA0"), std::string::npos) << c.reason;
  EXPECT_NE(c.reason.find("not the station"), std::string::npos) << c.reason;
  EXPECT_THROW(OpenStationPort(s), PortError);
  // A USB port that is not the one asked for.
  s.path = (dev_ / "ttyUSB0").string();
  s.usb_vid = 0x0483;
  EXPECT_THROW(ChooseStationPort(s), PortError);
}

TEST(Port, RefusesTheConsoleUartByNameWithoutTouchingIt) {
  for (const char* p : {"/dev/ttyS0", "/dev/ttyS1"}) {
    const PortCheck c = CheckPort(p);
    EXPECT_EQ(c.kind, PortKind::kRefused) << p;
    EXPECT_NE(c.reason.find(p), std::string::npos) << c.reason;
    PortSelector s;
    s.path = p;
    try {
      OpenStationPort(s);
      FAIL() << p << " must be refused";
    } catch (const PortError& e) {
      EXPECT_NE(std::string(e.what()).find("refusing"), std::string::npos) << e.what();
    }
  }
}

TEST(Port, RefusesASymlinkToTheConsoleUart) {
  const fs::path link = fs::temp_directory_path() / ("cib_port_test_ttyS_" + std::to_string(getpid()));
  fs::remove(link);
  fs::create_symlink("/dev/ttyS0", link);
  const PortCheck c = CheckPort(link.string());
  EXPECT_EQ(c.kind, PortKind::kRefused);
  EXPECT_NE(c.reason.find(link.string()), std::string::npos) << c.reason;
  fs::remove(link);
}

TEST(Port, PtyAndASymlinkToItGoToTermios) {
  int m, sl;
  char name[128];
  ASSERT_EQ(openpty(&m, &sl, name, nullptr, nullptr), 0);
  EXPECT_EQ(CheckPort(name).kind, PortKind::kPty);
  const fs::path link = fs::temp_directory_path() / ("cib_port_test_pty_" + std::to_string(getpid()));
  fs::remove(link);
  fs::create_symlink(name, link);
  const PortCheck c = CheckPort(link.string());
  EXPECT_EQ(c.kind, PortKind::kPty);
  EXPECT_EQ(c.resolved, name);
  PortSelector s;
  s.path = link.string();
  auto port = OpenStationPort(s);
  EXPECT_STREQ(port->backend(), "termios");
  // Bytes both ways, zeros and 0xFF included (raw mode: no translation, no echo).
  const uint8_t out[] = {0x00, 0x0A, 0x0D, 0x11, 0x13, 0x7F, 0xFF, 0x03};
  port->WriteAll(out, sizeof out, 1000);
  uint8_t in[16];
  size_t got = 0;
  for (int i = 0; i < 200 && got < sizeof out; ++i) {
    const ssize_t k = ::read(m, in + got, sizeof in - got);
    if (k > 0) got += static_cast<size_t>(k); else usleep(1000);
  }
  ASSERT_EQ(got, sizeof out);
  EXPECT_EQ(0, memcmp(in, out, sizeof out));
  ASSERT_EQ(::write(m, out, sizeof out), static_cast<ssize_t>(sizeof out));
  got = 0;
  for (int i = 0; i < 200 && got < sizeof out; ++i) {
    got += port->ReadSome(in + got, sizeof in - got);
    if (got < sizeof out) usleep(1000);
  }
  ASSERT_EQ(got, sizeof out);
  EXPECT_EQ(0, memcmp(in, out, sizeof out));
  // The other end goes away: the next read reports the port closed.
  ::close(m);
  ::close(sl);
  try {
    for (int i = 0; i < 100; ++i) {
      port->ReadSome(in, sizeof in);
      usleep(1000);
    }
    FAIL() << "reading a hung-up pty must throw";
  } catch (const PortError& e) {
    EXPECT_EQ(e.code(), CIB_LINK_CLOSED);
  }
  fs::remove(link);
}

TEST(Port, LibserialportBackendRefusesANonUsbPort) {
  // The second guard: even asked directly, the libserialport backend opens USB ports only.
  int m, sl;
  char name[128];
  ASSERT_EQ(openpty(&m, &sl, name, nullptr, nullptr), 0);
  try {
    SerialportPort::Open(name, 115200);
    FAIL() << "a pty is not a USB port";
  } catch (const PortError& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
  ::close(m);
  ::close(sl);
}

TEST(Port, RefusesARegularFileAndAMissingPath) {
  const fs::path f = fs::temp_directory_path() / ("cib_port_test_file_" + std::to_string(getpid()));
  std::ofstream(f) << "x";
  EXPECT_EQ(CheckPort(f.string()).kind, PortKind::kRefused);
  fs::remove(f);
  const PortCheck c = CheckPort("/dev/cib-no-such-port");
  EXPECT_EQ(c.kind, PortKind::kRefused);
  EXPECT_NE(c.reason.find("does not exist"), std::string::npos);
}

}  // namespace
