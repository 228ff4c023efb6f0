#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "daemon/tools/eval_report.h"
#include "daemon/tools/svg_plot.h"
#include "daemon/tools/worst_frames.h"

namespace stepguard::report_test {
namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

Plot unit_plot() {
  Plot p;
  p.id = "t";
  p.title = "ROC <a & b>";
  p.x.min = 0.0;
  p.x.max = 1.0;
  p.y.min = 0.0;
  p.y.max = 1.0;
  p.width_px = 178;  // a plot area of 100 x 100 px from (62, 30)
  p.height_px = 178;
  return p;
}

TEST(SvgPlot, MapsPointsIntoThePlotArea) {
  Plot p = unit_plot();
  PlotSeries s;
  s.points = {{0.0, 0.0}, {0.5, 0.25}, {1.0, 1.0}};
  p.series.push_back(s);
  const std::string svg = render_svg(p);
  // x 0..1 -> 62..162, y 0..1 -> 130..30.
  EXPECT_NE(svg.find("points=\"62,130 112,105 162,30\""), std::string::npos) << svg;
  EXPECT_NE(svg.find("ROC &lt;a &amp; b&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("<a &"), std::string::npos);
}

TEST(SvgPlot, ANaNBreaksTheLineAndALonePointIsOnlyAMarker) {
  Plot p = unit_plot();
  PlotSeries broken;
  broken.points = {{0.0, 0.0}, {0.1, 0.1}, {0.2, std::nan("")}, {0.3, 0.3}, {0.4, 0.4}};
  PlotSeries lone;
  lone.points = {{0.5, 0.5}};
  lone.markers = true;
  p.series = {broken, lone};
  const std::string svg = render_svg(p);
  EXPECT_EQ(count(svg, "<polyline class=\"series\""), 2);
  EXPECT_EQ(count(svg, "<circle"), 1);
}

TEST(SvgPlot, LogAxisTicksAtDecades) {
  Plot p = unit_plot();
  p.x.min = 1e-3;
  p.x.max = 1.0;
  p.x.log = true;
  const std::string svg = render_svg(p);
  for (const char* tick : {">0.001<", ">0.01<", ">0.1<", ">1<"}) {
    EXPECT_NE(svg.find(tick), std::string::npos) << tick;
  }
  // 0.01 is a third of the way along the decades.
  EXPECT_NE(svg.find("x1=\"95.3333\""), std::string::npos) << svg;
}

TEST(Report, Base64MatchesRfc4648) {
  const auto encode = [](const std::string& s) {
    return base64(std::vector<unsigned char>(s.begin(), s.end()));
  };
  EXPECT_EQ(encode(""), "");
  EXPECT_EQ(encode("f"), "Zg==");
  EXPECT_EQ(encode("fo"), "Zm8=");
  EXPECT_EQ(encode("foo"), "Zm9v");
  EXPECT_EQ(encode("foob"), "Zm9vYg==");
  EXPECT_EQ(encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64({0xff, 0xfe, 0x00}), "//4A");
}

TEST(Report, AMissedDropOffDecidedSafeIsTheWorstError) {
  using S = DropOffState;
  EXPECT_EQ(error_severity(S::kDanger, S::kDanger), 0.0);
  EXPECT_EQ(error_severity(S::kSafe, S::kSafe), 0.0);
  const double missed_as_safe = error_severity(S::kDanger, S::kSafe);
  const double false_danger = error_severity(S::kSafe, S::kDanger);
  const double missed_unread = error_severity(S::kDanger, S::kUnknown);
  const double late = error_severity(S::kDanger, S::kWarning);
  const double early = error_severity(S::kWarning, S::kDanger);
  const double floor_unread = error_severity(S::kSafe, S::kUnknown);
  EXPECT_GT(missed_as_safe, false_danger);
  EXPECT_GT(missed_as_safe, missed_unread);
  EXPECT_GT(false_danger, late);
  EXPECT_GT(late, early);
  EXPECT_GT(early, floor_unread);
  EXPECT_GT(floor_unread, 0.0);
  // Whole steps apart: the confidence added within a step (below 1) never reorders them.
  EXPECT_GE(missed_as_safe - false_danger, 1.0);
}

TEST(Report, PageHoldsTablesCurvesAndItsOwnCheck) {
  EvalReport r;
  r.command = "stepguard eval <x>";
  r.width_px = 320;
  r.height_px = 240;
  r.params = default_training_params(0.78, 0.01, 0.3);
  ReportCurveSet set{"all", {}};
  set.scenes.resize(1);
  TrainingFrame f;
  f.label = DropOffState::kDanger;
  for (HeightHistogram* h : {&f.lower, &f.upper}) {
    h->counts.assign(120, 0);
    h->counts[100] = 50;
    h->counts[78] = 50;
    h->pixels = h->valid = 100;
  }
  set.scenes[0].frames.push_back(f);
  f.label = DropOffState::kSafe;
  f.lower.counts[100] = f.upper.counts[100] = 0;
  f.lower.counts[78] = f.upper.counts[78] = 100;
  set.scenes[0].frames.push_back(f);
  r.curve_sets.push_back(set);
  ConfusionMatrix m;
  m.add(DropOffState::kDanger, DropOffState::kDanger);
  m.add(DropOffState::kSafe, DropOffState::kSafe);
  r.groups.push_back({"all", m, 1});
  r.scenes.push_back({"scene", m, 1});
  const std::string dir = ::testing::TempDir() + "/stepguard-report-unit";
  const std::string path = write_report(dir, r);
  std::ifstream in(path);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(count(html, "<svg "), 8);  // ROC, PR, ACC(T_Gl), ACC(T_Rl) for both problems
  EXPECT_NE(html.find("all (AUC 1.000)"), std::string::npos);
  EXPECT_NE(html.find("stepguard eval &lt;x&gt;"), std::string::npos);
  EXPECT_NE(html.find("id=\"page-check\" data-ok=\"false\""), std::string::npos);
  EXPECT_NE(html.find("No frame was decided wrongly."), std::string::npos);
  EXPECT_EQ(html.find("http"), std::string::npos);  // nothing to fetch
}

}  // namespace
}  // namespace stepguard::report_test
