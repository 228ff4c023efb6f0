#pragma once

#include <array>
#include <string_view>

namespace stepguard {

// The board's time for one frame: five decisions a second, the least a walker at 1.4 m/s
// needs (descending-stairs-low-power-stereo.txt, section 5.4: 200 ms per frame).
inline constexpr double kBoardFrameBudgetMs = 200.0;

// One stage's share of that frame on the board (one Cortex-A8 core at 800 MHz, the paper's
// board), in ms per frame the stage runs on. `stepguard bench --stages` holds each stage's
// p99 to it.
struct StageBudget {
  std::string_view stage;  // as `stepguard bench --stages` names its column
  double board_ms;
};

// The matcher is most of a frame (86 % of the paper's, section 5.4), so it has half; the
// stages over the disparity image have what a pass or two over it costs on the board. The
// staircase model runs every staircase.every_n_frames and after the report has gone to the
// alert stage, so it never delays a drop-off warning, but it must still end before the next
// frame comes. The stages' budgets sum to the frame's.
inline constexpr std::array<StageBudget, 7> kStageBudgets{{
    {"rectify", 15.0},
    {"match", 100.0},
    {"ground", 15.0},
    {"classify", 10.0},
    {"obstacles", 15.0},
    {"free path", 15.0},
    {"stairs", 30.0},
}};

}  // namespace stepguard
