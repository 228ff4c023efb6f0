// The robustness matrix of `stepguard eval --impaired` (issue 23): its specs, its cells'
// rates and its layout.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "daemon/tools/robustness_matrix.h"

namespace stepguard {
namespace {

namespace fs = std::filesystem;

RobustnessCell cell(const std::string& axis, const std::string& severity,
                    const ConfusionMatrix& pooled) {
  return {{axis, severity, severity + " label", {"walk"}}, pooled};
}

TEST(RobustnessMatrix, ACellCountsRecallFalseDangerAndUnknownOverItsFrames) {
  ConfusionMatrix m;
  for (int i = 0; i < 98; ++i) {
    m.add(DropOffState::kDanger, DropOffState::kDanger);
  }
  m.add(DropOffState::kDanger, DropOffState::kWarning);
  m.add(DropOffState::kDanger, DropOffState::kUnknown);  // an unknown danger is missed
  for (int i = 0; i < 196; ++i) {
    m.add(DropOffState::kSafe, DropOffState::kSafe);
  }
  m.add(DropOffState::kSafe, DropOffState::kDanger);
  m.add(DropOffState::kSafe, DropOffState::kDanger);
  m.add(DropOffState::kSafe, DropOffState::kUnknown);
  m.add(DropOffState::kSafe, DropOffState::kUnknown);
  m.add(DropOffState::kWarning, DropOffState::kDanger);  // neither recall nor false danger
  const RobustnessCell c = cell("gain", "target", m);
  EXPECT_DOUBLE_EQ(c.danger_recall(), 0.98);
  EXPECT_DOUBLE_EQ(c.false_danger(), 0.01);
  EXPECT_DOUBLE_EQ(c.unknown(), 3.0 / 301.0);
  // No frames of a kind: no rate, not a perfect one.
  EXPECT_TRUE(std::isnan(cell("x", "y", ConfusionMatrix{}).danger_recall()));
}

TEST(RobustnessMatrix, RowsAndColumnsFollowTheAxesGivenAndAOneCellRowDoesNotOrderThem) {
  ConfusionMatrix m;
  m.add(DropOffState::kSafe, DropOffState::kSafe);
  const RobustnessMatrix matrix = make_matrix(
      320, 240,
      {cell("ideal rig", "target", m), cell("gain", "mild", m), cell("gain", "target", m),
       cell("gain", "severe", m), cell("baseline", "severe", m), cell("baseline", "mild", m)});
  EXPECT_EQ(matrix.axes, (std::vector<std::string>{"ideal rig", "gain", "baseline"}));
  EXPECT_EQ(matrix.severities, (std::vector<std::string>{"mild", "target", "severe"}));
  ASSERT_NE(matrix.cell("baseline", "mild"), nullptr);
  EXPECT_EQ(matrix.cell("baseline", "target"), nullptr);
  EXPECT_EQ(matrix.cell("gain", "severe")->walks.label, "severe label");
}

TEST(RobustnessMatrix, ASpecNamesItsAxisSeverityLabelAndFolders) {
  const fs::path dir = fs::temp_directory_path() / "stepguard-robustness-test";
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  const std::string a = (dir / "a").string(), b = (dir / "b").string();
  const std::vector<ImpairedWalks> walks =
      parse_impaired({"row-offset/target/1 px=" + a + "," + b, "gain/mild=" + a});
  ASSERT_EQ(walks.size(), 2U);
  EXPECT_EQ(walks[0].axis, "row-offset");
  EXPECT_EQ(walks[0].severity, "target");
  EXPECT_EQ(walks[0].label, "1 px");
  EXPECT_EQ(walks[0].dirs, (std::vector<std::string>{a, b}));
  EXPECT_EQ(walks[1].label, "");
  const std::vector<std::string> bad_specs = {std::string("row-offset=") + a,
                                              "row-offset/target",
                                              "/target=" + a,
                                              "a/b/c/d=" + a,
                                              "gain/mild=" + (dir / "missing").string(),
                                              "gain/mild="};
  for (const std::string& bad : bad_specs) {
    try {
      parse_impaired({bad});
      ADD_FAILURE() << bad << " was taken";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--impaired"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

TEST(RobustnessMatrix, TheTableMarksTheCellsThatMissTheBar) {
  ConfusionMatrix good, bad;
  for (int i = 0; i < 100; ++i) {
    good.add(DropOffState::kDanger, DropOffState::kDanger);
    good.add(DropOffState::kSafe, DropOffState::kSafe);
    bad.add(DropOffState::kDanger, DropOffState::kDanger);
    bad.add(DropOffState::kSafe, i < 5 ? DropOffState::kDanger : DropOffState::kSafe);
  }
  const RobustnessMatrix matrix =
      make_matrix(102, 76, {cell("baseline", "mild", good), cell("baseline", "severe", bad)});
  std::ostringstream html;
  robustness_section(html, {matrix});
  const std::string page = html.str();
  EXPECT_NE(page.find("102&times;76"), std::string::npos);
  // One cell marked: the one with 5 % false danger.
  EXPECT_EQ(page.find("class=\"miss\""), page.rfind("class=\"miss\""));
  EXPECT_NE(page.find("false danger 5.0 %"), std::string::npos);
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* out = open_memstream(&text, &size);
  json_matrix(out, matrix);
  std::fclose(out);
  const std::string json(text, size);
  std::free(text);
  EXPECT_NE(json.find("\"severity\":\"severe\""), std::string::npos);
  EXPECT_NE(json.find("\"false_danger\":0.050000"), std::string::npos);

  // All unknown: undecided and told (a fault), not a miss.
  ConfusionMatrix told;
  for (int i = 0; i < 100; ++i) {
    told.add(DropOffState::kDanger, DropOffState::kUnknown);
    told.add(DropOffState::kSafe, DropOffState::kUnknown);
  }
  std::ostringstream grey;
  robustness_section(grey, {make_matrix(102, 76, {cell("baseline", "severe", told)})});
  EXPECT_NE(grey.str().find("class=\"told\""), std::string::npos);
  EXPECT_EQ(grey.str().find("class=\"miss\""), std::string::npos);
}

}  // namespace
}  // namespace stepguard
