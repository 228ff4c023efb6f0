#pragma once

#include <cstdint>
#include <string>

namespace stepguard {

// How the two views reach the board: two V4L2 devices (one per camera), or one device
// whose every frame holds both views side by side (left view in the left half).
enum class CameraLayout : std::uint8_t { kTwoDevices, kSideBySide };

// The pixel format asked of the cameras; every one is turned into 8-bit grey. The packed
// colour formats are named by their bytes in memory, as OpenCV names them: bgr24 is
// V4L2's BGR3 and libcamera's RGB888, rgb24 is V4L2's RGB3 and libcamera's BGR888.
enum class CameraPixelFormat : std::uint8_t { kGrey, kYuyv, kMjpeg, kBgr24, kRgb24 };

// Live stereo capture, through V4L2 or libcamera. With libcamera the devices are camera
// ids as `cam --list` prints them, or their index in that list ("0", "1").
struct CameraParams {
  std::string left_device = "/dev/video0";   // the left camera, or the side-by-side device
  std::string right_device = "/dev/video1";  // the right camera (two-devices layout)
  CameraLayout layout = CameraLayout::kTwoDevices;
  CameraPixelFormat pixel_format = CameraPixelFormat::kYuyv;
  int width_px = 640;              // of one view (a side-by-side frame is twice as wide)
  int height_px = 480;             // of one view
  double fps = 30.0;               // frame rate asked of the driver
  int buffers = 4;                 // mmap buffers per device
  double pair_tolerance_ms = 5.0;  // left and right frames further apart are not a pair
  double frame_timeout_s = 0.5;    // no frame for this long: the camera is lost
  double reopen_max_s = 2.0;       // longest wait between attempts to reopen a lost camera
};

}  // namespace stepguard
