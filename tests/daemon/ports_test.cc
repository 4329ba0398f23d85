// `cib ports` on a fake /sys/class/tty and /dev: the USB facts are listed and the station is the
// port the selection matches (or none, with the reason and exit 1).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#ifdef CIB_PORTS_VIRTUAL_CAMERA
#include "support/virtual_camera.h"
#endif

namespace {

namespace fs = std::filesystem;

struct Out {
  int rc = -1;
  std::string text;
};

Out Shell(const std::string& cmd) {
  Out o;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  char buf[512];
  while (p && std::fgets(buf, sizeof buf, p)) o.text += buf;
  const int st = p ? ::pclose(p) : -1;
  o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

class PortsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cib_ports_cli_XXXXXX";
    root_ = ::mkdtemp(tmpl);
    sys_ = root_ / "sys/class/tty";
    dev_ = root_ / "dev";
    fs::create_directories(sys_);
    fs::create_directories(dev_);
    AddUsb("ttyACM0", "1-1", "0483", "5740", "CIB0001", "CIB Station");
    AddUsb("ttyUSB0", "1-2", "0403", "6001", "FT12345", "FT232R USB UART");
  }
  void TearDown() override { fs::remove_all(root_); }
  void AddUsb(const std::string& tty, const std::string& usb, const std::string& vid, const std::string& pid,
              const std::string& serial, const std::string& product) {
    const fs::path udev = root_ / "sys/devices/pci0000:00/usb1" / usb;
    const fs::path iface = udev / (usb + ":1.0");
    fs::create_directories(iface / "tty" / tty);
    std::ofstream(udev / "idVendor") << vid << "\n";
    std::ofstream(udev / "idProduct") << pid << "\n";
    std::ofstream(udev / "serial") << serial << "\n";
    std::ofstream(udev / "manufacturer") << "maker\n";
    std::ofstream(udev / "product") << product << "\n";
    fs::create_directories(sys_ / tty);
    fs::create_directory_symlink(iface, sys_ / tty / "device");
    std::ofstream(dev_ / tty) << "";
  }
  Out Ports(const std::string& args) {
    return Shell(std::string(CIB_CLI_PATH) + " ports --sys-class-tty " + sys_.string() + " --dev-dir " + dev_.string() +
                 " " + args);
  }
  fs::path root_, sys_, dev_;
};

TEST_F(PortsTest, ListsUsbFactsAndMarksTheMatchingPort) {
  const Out o = Ports("--vid 0483 --pid 5740");
  EXPECT_EQ(o.rc, 0) << o.text;
  EXPECT_NE(o.text.find("* " + (dev_ / "ttyACM0").string()), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("  " + (dev_ / "ttyUSB0").string()), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("0403:6001"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("FT12345"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("station: " + (dev_ / "ttyACM0").string()), std::string::npos) << o.text;
}

TEST_F(PortsTest, SerialNumberPicksAmongAdapters) {
  const Out o = Ports("--serial FT12345");
  EXPECT_EQ(o.rc, 0) << o.text;
  EXPECT_NE(o.text.find("station: " + (dev_ / "ttyUSB0").string()), std::string::npos) << o.text;
}

TEST_F(PortsTest, AmbiguousOrBadSelection) {
  const Out several = Ports("");
  EXPECT_EQ(several.rc, 1) << several.text;
  EXPECT_NE(several.text.find("several"), std::string::npos) << several.text;
  const Out none = Ports("--vid 1234");
  EXPECT_EQ(none.rc, 1) << none.text;
  EXPECT_NE(none.text.find("station: none"), std::string::npos) << none.text;
  const Out bad = Ports("--vid zz");
  EXPECT_EQ(bad.rc, 2) << bad.text;
  EXPECT_NE(bad.text.find("--vid"), std::string::npos) << bad.text;
}

#ifdef CIB_PORTS_VIRTUAL_CAMERA
// Beside the serial ports, the cameras, each with the [camera] source that names it: libgphoto2's
// virtual camera (a Nikon D750 on vusb) and Aravis's in-process fake camera.
TEST_F(PortsTest, ListsTheCamerasBesideTheSerialPortsWithTheirSources) {
  std::string why;
  if (!cib::testing::VirtualCamera::Use(&why)) GTEST_SKIP() << why;  // its variables reach `cib ports`
  cib::testing::VirtualCamera::Unplug(false);
  const Out o = Ports("--vid 0483 --pid 5740 --aravis-fake");
  EXPECT_EQ(o.rc, 0) << o.text;
  EXPECT_NE(o.text.find("cameras ([camera] source):\n"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("  gphoto2:usb:"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("Nikon DSC D750 (or \"gphoto2:Nikon DSC D750\")"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("  aravis:"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find(", Fake"), std::string::npos) << o.text;
  // Unplugged, it is gone from the list; and --no-cameras lists none.
  cib::testing::VirtualCamera::Unplug(true);
  const Out gone = Ports("--vid 0483 --pid 5740");
  cib::testing::VirtualCamera::Unplug(false);
  EXPECT_EQ(gone.rc, 0) << gone.text;
  EXPECT_EQ(gone.text.find("Nikon DSC D750"), std::string::npos) << gone.text;
  const Out ports_only = Ports("--vid 0483 --pid 5740 --no-cameras");
  EXPECT_EQ(ports_only.text.find("camera"), std::string::npos) << ports_only.text;
  EXPECT_EQ(ports_only.rc, 0);
}
#endif

}  // namespace
