#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "pipeline/ground/gait_params.h"

namespace stepguard {

// What the motion looks like.
enum class GaitState : std::uint8_t {
  kUnknown,   // too little motion seen yet to tell
  kStill,     // the user is standing: the motion is below still_amplitude_deg
  kWalking,   // a rhythm is locked and predicts the motion
  kUnsteady,  // moving, but with no rhythm the model explains
};

std::string_view to_string(GaitState state);

// Pitch and roll of the camera, degrees.
struct Attitude {
  double pitch_deg = 0.0;
  double roll_deg = 0.0;
};

// The rhythm last read: eq. 1's parameters for both rotations.
struct GaitRhythm {
  double roll_frequency_hz = 0.0;  // stride frequency; pitch runs at pitch_harmonic times it
  double pitch_amplitude_deg = 0.0, pitch_offset_deg = 0.0;
  double roll_amplitude_deg = 0.0, roll_offset_deg = 0.0;
  double explained_share = 0.0;  // weighted share of the motion's variance the sinusoids explain
};

// The walking model of robotic-sensing-partially-sighted.txt section 2: it reads the
// frequency, phase, amplitude and offset of pitch and roll from the recent motion (from an
// IMU, or from the tracked ground itself) and predicts the attitude at a later time.
//
// The paper extracts the parameters with Gabor wavelets and refines them with an iterated
// EKF, because its double-sided wavelets describe the signal half a wavelet in the past.
// Here each candidate frequency gets a weighted least-squares fit of eq. 1 over the window,
// with weights falling with age (a one-sided, causal wavelet), so the fitted phase is the
// current one and no filter is needed to bring it forward. The 2:1 coupling ties both
// rotations to one frequency, searched on a grid and refined by a parabola.
//
// The window's buffer is sized at construction: add() and predict() allocate nothing.
class GaitModel {
 public:
  explicit GaitModel(const GaitParams& params);

  // A motion sample; timestamps must not go back (an older sample is ignored).
  void add(std::int64_t t_ns, const Attitude& attitude);

  GaitState state() const { return state_; }
  const GaitRhythm& rhythm() const { return rhythm_; }

  // The attitude eq. 1 predicts at t_ns while walking; empty otherwise.
  std::optional<Attitude> predict(std::int64_t t_ns) const;

  // Forgets all motion (the camera was moved, the stream restarted).
  void reset();

 private:
  struct Sample {
    std::int64_t t_ns;
    Attitude attitude;
  };
  const Sample& sample(std::size_t i) const;  // 0 = oldest in the window
  void refit();
  double explained(double roll_frequency_hz, GaitRhythm* rhythm, double* pitch_phase,
                   double* roll_phase) const;

  GaitParams params_;
  std::vector<Sample> ring_;
  std::vector<double> age_s_, weight_;  // per window sample, filled by refit()
  std::size_t head_ = 0, size_ = 0;
  std::int64_t last_fit_ns_ = 0;
  std::int64_t searched_ns_ = -1;  // when the whole frequency band was last searched
  GaitState state_ = GaitState::kUnknown;
  GaitRhythm rhythm_;
  std::int64_t fit_t_ns_ = 0;                    // the time the phases below refer to
  double pitch_phase_ = 0.0, roll_phase_ = 0.0;  // eq. 1's theta at fit_t_ns_, radians
};

}  // namespace stepguard
