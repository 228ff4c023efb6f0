#pragma once

#include <string>

namespace stepguard {

// How cues sound (navigation-assistance-rgbd.txt, section 6): beeps whose pitch rises as
// the hazard nears within a safety area and which sit in the ear of the hazard's side;
// spoken phrases only for dangers and faults. Phrases are synthesised once at start, so
// speaking adds no synthesis delay.
struct AudioParams {
  bool enabled = true;              // the service plays cues (replay only with --audio)
  std::string device = "default";   // ALSA PCM name
  int sample_rate_hz = 22050;       // espeak-ng's own rate: phrases need no resampling
  int period_ms = 10;               // ALSA period: a danger cuts in within about two
  double volume = 0.6;              // peak amplitude, share of full scale
  double safety_distance_m = 2.0;   // pitch follows distance inside this (the paper's 2 m)
  double near_tone_hz = 1400.0;     // beep pitch at the user's feet
  double far_tone_hz = 600.0;       // beep pitch at the safety distance and beyond
  double beep_s = 0.08;             // length of one beep
  double danger_repeat_s = 0.30;    // beep period while a danger lasts
  double warning_repeat_s = 1.20;   // beep period while a warning lasts
  double obstacle_repeat_s = 0.90;  // double-beep period while an obstacle is near
  double fault_repeat_s = 4.0;      // a fault is told again this often until it clears
  bool speak = true;                // say the phrases below (else beeps only)
  double phrase_cooldown_s = 5.0;   // a danger back sooner than this after its phrase beeps only
  std::string language = "en";      // espeak-ng voice
  std::string danger_phrase = "step down ahead";
  std::string fault_phrase = "camera fault";  // the cameras are gone (FaultKind::kCamera)
  std::string blind_phrase = "cannot see";    // no readable depth (kCannotSee)
  std::string dark_phrase = "too dark";       // no readable depth, dark frames (kTooDark)
  std::string stall_phrase = "system fault";  // frames stopped reaching the arbiter (kStalled)
  // the rig is out of line beyond what the check corrects (kCalibration)
  std::string calibration_phrase = "calibration check needed";
  std::string stairs_up_phrase = "stairs up";
  std::string stairs_down_phrase = "stairs down";
  std::string possible_stairs_phrase = "possible stairs";  // seen in the image, not in depth
  std::string imu_lost_phrase = "motion sensor lost";      // the IMU is gone (a notice)
};

}  // namespace stepguard
