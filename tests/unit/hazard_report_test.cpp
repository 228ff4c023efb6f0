#include "pipeline/hazards/hazard_report.h"

#include <gtest/gtest.h>

namespace stepguard::hazard_report_test {
namespace {

TEST(HazardReport, StateNamesAreTheFieldsWords) {
  EXPECT_EQ(to_string(DropOffState::kDanger), "danger");
  EXPECT_EQ(to_string(DropOffState::kWarning), "warning");
  EXPECT_EQ(to_string(DropOffState::kSafe), "safe");
  EXPECT_EQ(to_string(DropOffState::kUnknown), "unknown");
  EXPECT_EQ(to_string(Side::kLeft), "left");
}

}  // namespace
}  // namespace stepguard::hazard_report_test
