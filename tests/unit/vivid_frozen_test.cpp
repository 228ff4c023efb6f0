// A real driver's frozen picture (issue 25): vivid's test pattern held still (no movement,
// no on-screen text), read through the V4L2 source as the service reads cameras, is a frozen
// camera by the detector's still rule; its moving pattern is not. Runs in the device VM
// (tests/vm), where STEPGUARD_VIVID names vivid's platform device; skipped elsewhere.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include "drivers/v4l2_stereo_source.h"
#include "pipeline/health/frame_change.h"
#include "pipeline/health/frozen_camera_detector.h"

namespace stepguard::vivid_frozen_test {
namespace {

// Sets a menu control by the names vivid gives it and its item; false when the device has
// no such control or item.
bool set_menu(const std::string& device, const std::string& control, const std::string& item) {
  const int fd = open(device.c_str(), O_RDWR);
  if (fd < 0) {
    return false;
  }
  bool done = false;
  v4l2_queryctrl query{};
  query.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (!done && ioctl(fd, VIDIOC_QUERYCTRL, &query) == 0) {
    if (control == reinterpret_cast<const char*>(query.name) && query.type == V4L2_CTRL_TYPE_MENU) {
      for (auto index = static_cast<std::uint32_t>(query.minimum);
           index <= static_cast<std::uint32_t>(query.maximum) && !done; ++index) {
        v4l2_querymenu menu{};
        menu.id = query.id;
        menu.index = index;
        if (ioctl(fd, VIDIOC_QUERYMENU, &menu) == 0 &&
            item == reinterpret_cast<const char*>(menu.name)) {
          v4l2_control set{};
          set.id = query.id;
          set.value = static_cast<std::int32_t>(index);
          done = ioctl(fd, VIDIOC_S_CTRL, &set) == 0;
        }
      }
    }
    query.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  close(fd);
  return done;
}

// The item a menu control is set to now, empty when there is no such control.
std::string menu_item(const std::string& device, const std::string& control) {
  const int fd = open(device.c_str(), O_RDWR);
  if (fd < 0) {
    return {};
  }
  std::string item;
  v4l2_queryctrl query{};
  query.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (item.empty() && ioctl(fd, VIDIOC_QUERYCTRL, &query) == 0) {
    if (control == reinterpret_cast<const char*>(query.name)) {
      v4l2_control get{};
      get.id = query.id;
      v4l2_querymenu menu{};
      menu.id = query.id;
      if (ioctl(fd, VIDIOC_G_CTRL, &get) == 0) {
        menu.index = static_cast<std::uint32_t>(get.value);
        if (ioctl(fd, VIDIOC_QUERYMENU, &menu) == 0) {
          item = reinterpret_cast<const char*>(menu.name);
        }
      }
    }
    query.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  close(fd);
  return item;
}

CameraParams vivid_pair() {
  CameraParams params;
  params.left_device = "/dev/video0";
  params.right_device = "/dev/video1";
  params.pixel_format = CameraPixelFormat::kGrey;
  params.width_px = 320;
  params.height_px = 180;
  params.fps = 30.0;
  params.pair_tolerance_ms = 17.0;
  return params;
}

// Reads `pairs` pairs through the detector (the rig taken as still: the VM has no IMU);
// returns the pair it was first told frozen at, -1 for none.
int first_frozen(V4l2StereoSource& source, int pairs, double still_after_s) {
  FrameChange left, right;
  FrozenCameraParams params;
  params.still_after_s = still_after_s;
  FrozenCameraDetector detector(params);
  StereoFrame frame;
  for (int i = 0; i < pairs; ++i) {
    if (!source.read(frame)) {
      ADD_FAILURE() << "the source stopped at pair " << i;
      return -1;
    }
    const double change = std::min(left.update(frame.left), right.update(frame.right));
    if (detector.update(frame.t_ns, change, false)) {
      return i;
    }
  }
  return -1;
}

TEST(V4l2VividFrozen, AHeldPatternIsAFrozenCameraAndAMovingOneIsNot) {
  if (std::getenv("STEPGUARD_VIVID") == nullptr) {
    GTEST_SKIP() << "no vivid devices here (the test VM of tests/vm sets STEPGUARD_VIVID)";
  }
  // The controls as the other tests (and the service's run after them) found them.
  const std::string movement = menu_item("/dev/video0", "Horizontal Movement");
  const std::string osd = menu_item("/dev/video0", "OSD Text Mode");
  ASSERT_FALSE(movement.empty());
  ASSERT_FALSE(osd.empty());
  for (const char* device : {"/dev/video0", "/dev/video1"}) {
    ASSERT_TRUE(set_menu(device, "Horizontal Movement", "Move Right")) << device;
    ASSERT_TRUE(set_menu(device, "OSD Text Mode", "All")) << device;
  }
  {
    V4l2StereoSource source(vivid_pair(), {});
    ASSERT_TRUE(source.streaming());
    EXPECT_EQ(first_frozen(source, 90, 1.0), -1) << "a moving pattern read as frozen";
  }
  for (const char* device : {"/dev/video0", "/dev/video1"}) {
    ASSERT_TRUE(set_menu(device, "Horizontal Movement", "No Movement")) << device;
    ASSERT_TRUE(set_menu(device, "OSD Text Mode", "None")) << device;
  }
  {
    V4l2StereoSource source(vivid_pair(), {});
    ASSERT_TRUE(source.streaming());
    // 1 s of exactly the same image at 30 frames/s: frozen by pair 31 or so.
    const int frozen = first_frozen(source, 90, 1.0);
    std::printf("vivid held still: frozen at pair %d (30 frames/s)\n", frozen);
    EXPECT_GE(frozen, 25);
    EXPECT_LE(frozen, 40);
  }
  for (const char* device : {"/dev/video0", "/dev/video1"}) {
    EXPECT_TRUE(set_menu(device, "Horizontal Movement", movement));
    EXPECT_TRUE(set_menu(device, "OSD Text Mode", osd));
  }
}

}  // namespace
}  // namespace stepguard::vivid_frozen_test
