#include "daemon/tools/eval_report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "daemon/tools/svg_plot.h"
#include "drivers/file_io.h"
#include "pipeline/evaluation/operating_curve.h"

namespace stepguard {

namespace {

const char* const kPalette[] = {"#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd",
                                "#8c564b", "#17becf", "#e377c2", "#7f7f7f"};

const char* colour(std::size_t i) {
  return kPalette[i % (sizeof kPalette / sizeof kPalette[0])];
}

std::string fixed(double v, int digits = 3) {
  if (std::isnan(v)) {
    return "\u2013";  // no frames of the kind: an en dash, in HTML and SVG alike
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

const char* problem_name(BinaryProblem p) {
  return p == BinaryProblem::kDangerVsOthers ? "danger vs others" : "danger vs safe";
}

PlotAxis axis(std::string label, double min, double max, bool log = false) {
  PlotAxis a;
  a.label = std::move(label);
  a.min = min;
  a.max = max;
  a.log = log;
  return a;
}

Plot plot(std::string id, std::string title, PlotAxis x, PlotAxis y) {
  Plot p;
  p.id = std::move(id);
  p.title = std::move(title);
  p.x = std::move(x);
  p.y = std::move(y);
  p.legend_at_bottom = true;
  return p;
}

PlotSeries series(std::string name, const char* colour_code, bool markers = false,
                  bool dashed = false) {
  PlotSeries s;
  s.name = std::move(name);
  s.colour = colour_code;
  s.markers = markers;
  s.dashed = dashed;
  return s;
}

// The configured operating point as a lone marked point.
PlotSeries operating_point(double x, double y, const char* colour_code) {
  PlotSeries s = series("", colour_code, true);
  s.points = {{x, y}};
  return s;
}

// ROC, precision-recall and accuracy against T_Gl and T_Rl of one binary problem, a line
// per curve set.
std::string curve_plots(const EvalReport& r, BinaryProblem problem, const std::string& id) {
  const std::string problem_text = problem_name(problem);
  Plot roc = plot(id + "-roc", "ROC, " + problem_text + " (T_Rl swept)",
                  axis("false positive rate (FPR)", -0.02, 1.02),
                  axis("true positive rate (TPR)", -0.02, 1.02));
  PlotSeries chance = series("", "#bbbbbb", false, true);
  chance.points = {{0.0, 0.0}, {1.0, 1.0}};
  roc.series.push_back(chance);
  Plot pr = plot(id + "-pr", "Precision-recall, " + problem_text, axis("recall (TPR)", -0.02, 1.02),
                 axis("precision (PPV)", -0.02, 1.02));
  const double camera_m = r.params.camera_height_m;
  Plot by_margin =
      plot(id + "-tgl", "Accuracy against T_Gl, " + problem_text,
           axis("T_Gl: depth below the camera counted as a drop (m)", camera_m, camera_m + 0.30),
           axis("accuracy (ACC)", -0.02, 1.02));
  by_margin.markers.push_back({camera_m + r.thresholds.lower.margin_m, "configured"});
  Plot by_ratio = plot(id + "-trl", "Accuracy against T_Rl, " + problem_text,
                       axis("T_Rl: share of the lower band below T_Gl", 1e-3, 1.0, true),
                       axis("accuracy (ACC)", -0.02, 1.02));
  by_ratio.markers.push_back({r.thresholds.lower.ratio, "configured"});

  const std::vector<double> ratios = roc_ratio_grid(120);
  std::vector<double> margins;
  for (int k = 0; k * r.params.bin_m <= 0.30 + 1e-9; ++k) {
    margins.push_back(k * r.params.bin_m);
  }
  for (std::size_t i = 0; i < r.curve_sets.size(); ++i) {
    const ReportCurveSet& set = r.curve_sets[i];
    const auto points = sweep_ratio(set.scenes, r.thresholds, r.params, problem, ratios);
    const CurveSummary summary = summarise_curve(points);
    PlotSeries roc_line = series(set.name + " (AUC " + fixed(summary.roc_auc) + ")", colour(i));
    PlotSeries pr_line =
        series(set.name + " (AP " + fixed(summary.average_precision) + ")", colour(i));
    PlotSeries ratio_line = series(set.name, colour(i));
    for (const OperatingPoint& p : points) {
      const BinaryRates rates = rates_of(p.counts);
      roc_line.points.push_back({rates.fpr, rates.tpr});
      if (!std::isnan(rates.ppv)) {
        pr_line.points.push_back({rates.tpr, rates.ppv});
      }
      if (p.threshold > 0.0) {
        ratio_line.points.push_back({p.threshold, rates.acc});
      }
    }
    // Points run from "everything danger" to "nothing": the ROC from (1,1) to (0,0).
    roc_line.points.push_back({0.0, 0.0});
    roc.series.push_back(roc_line);
    pr.series.push_back(pr_line);
    by_ratio.series.push_back(ratio_line);
    PlotSeries margin_line = series(set.name, colour(i));
    for (const OperatingPoint& p :
         sweep_margin(set.scenes, r.thresholds, r.params, problem, margins)) {
      margin_line.points.push_back({camera_m + p.threshold, rates_of(p.counts).acc});
    }
    by_margin.series.push_back(margin_line);
    // The configured thresholds' own operating point.
    const double here[] = {r.thresholds.lower.ratio};
    const BinaryRates at =
        rates_of(sweep_ratio(set.scenes, r.thresholds, r.params, problem, here)[0].counts);
    roc.series.push_back(operating_point(at.fpr, at.tpr, colour(i)));
    pr.series.push_back(operating_point(at.tpr, at.ppv, colour(i)));
  }
  return "<div class=\"plots\">" + render_svg(roc) + render_svg(pr) + render_svg(by_margin) +
         render_svg(by_ratio) + "</div>";
}

void rates_cells(std::ostringstream& html, const BinaryRates& r) {
  for (const double v : {r.acc, r.tpr, r.fpr, r.fnr, r.tnr, r.ppv}) {
    html << "<td>" << fixed(v) << "</td>";
  }
}

void measures_table(std::ostringstream& html, const std::vector<NamedMatrix>& rows) {
  html << "<table><thead><tr><th rowspan=\"2\">group</th><th rowspan=\"2\">scenes</th>"
          "<th rowspan=\"2\">frames</th><th colspan=\"6\">danger vs others</th>"
          "<th colspan=\"6\">danger vs safe</th></tr><tr>";
  for (int k = 0; k < 2; ++k) {
    html << "<th>ACC</th><th>TPR</th><th>FPR</th><th>FNR</th><th>TNR</th><th>PPV</th>";
  }
  html << "</tr></thead><tbody>";
  for (const NamedMatrix& m : rows) {
    html << "<tr><td>" << escape_xml(m.name) << "</td><td>" << m.scenes << "</td><td>"
         << m.matrix.frames() << "</td>";
    rates_cells(html, rates_of(m.matrix.danger_vs_others()));
    rates_cells(html, rates_of(m.matrix.danger_vs_safe()));
    html << "</tr>";
  }
  html << "</tbody></table>";
}

void confusion_table(std::ostringstream& html, const NamedMatrix& m) {
  const DropOffState labels[] = {DropOffState::kSafe, DropOffState::kWarning,
                                 DropOffState::kDanger};
  const DropOffState decided[] = {DropOffState::kUnknown, DropOffState::kSafe,
                                  DropOffState::kWarning, DropOffState::kDanger};
  html << "<table class=\"confusion\"><caption>" << escape_xml(m.name) << " (" << m.matrix.frames()
       << " frames)</caption><thead><tr><th>label \\ decided</th>";
  for (const DropOffState d : decided) {
    html << "<th>" << to_string(d) << "</th>";
  }
  html << "</tr></thead><tbody>";
  for (const DropOffState l : labels) {
    html << "<tr><th>" << to_string(l) << "</th>";
    for (const DropOffState d : decided) {
      const std::uint64_t n = m.matrix.count(l, d);
      const bool right = l == d;
      html << "<td class=\""
           << (n == 0  ? "zero"
               : right ? "right"
                       : "wrong")
           << "\">" << n << "</td>";
    }
    html << "</tr>";
  }
  html << "</tbody></table>";
}

void resolution_section(std::ostringstream& html, const EvalReport& r) {
  html << "<h2 id=\"resolution\">Resolution study</h2>";
  if (r.resolutions.empty()) {
    html << "<p>Not run: add <code>--resolution WxH</code> (repeatable) to the command.</p>";
    return;
  }
  PlotAxis x = axis("working resolution", -0.5, static_cast<double>(r.resolutions.size()) - 0.5);
  for (std::size_t i = 0; i < r.resolutions.size(); ++i) {
    x.ticks.emplace_back(static_cast<double>(i), std::to_string(r.resolutions[i].width_px) + "x" +
                                                     std::to_string(r.resolutions[i].height_px));
  }
  Plot measures = plot("res-measures", "Measures against resolution (danger vs others)", x,
                       axis("rate", -0.02, 1.02));
  const char* names[] = {"ACC", "TPR", "FPR", "PPV"};
  for (int k = 0; k < 4; ++k) {
    PlotSeries s = series(names[k], colour(static_cast<std::size_t>(k)), true);
    for (std::size_t i = 0; i < r.resolutions.size(); ++i) {
      const BinaryRates rates = rates_of(r.resolutions[i].pooled.danger_vs_others());
      const double v[] = {rates.acc, rates.tpr, rates.fpr, rates.ppv};
      s.points.push_back({static_cast<double>(i), v[k]});
    }
    measures.series.push_back(s);
  }
  double low = 1e9, high = 0.0;
  for (const ResolutionRow& row : r.resolutions) {
    low = std::min(low, std::max(row.cost50_ms, 1e-3));
    high = std::max(high, row.cost99_ms);
  }
  Plot cost = plot("res-cost", "Per-frame cost against resolution (one core)", x,
                   axis("match + classify (ms)", std::pow(10.0, std::floor(std::log10(low))),
                        std::pow(10.0, std::ceil(std::log10(std::max(high, low * 10.0)))), true));
  cost.legend_at_bottom = false;
  PlotSeries median = series("median", colour(0), true);
  PlotSeries p99 = series("99th percentile", colour(2), true, true);
  for (std::size_t i = 0; i < r.resolutions.size(); ++i) {
    median.points.push_back({static_cast<double>(i), r.resolutions[i].cost50_ms});
    p99.points.push_back({static_cast<double>(i), r.resolutions[i].cost99_ms});
  }
  cost.series = {median, p99};
  html << "<div class=\"plots\">" << render_svg(measures) << render_svg(cost) << "</div>";
  html << "<table><thead><tr><th>resolution</th><th>frames</th><th>ACC</th><th>TPR</th>"
          "<th>FPR</th><th>PPV</th><th>cost median (ms)</th><th>cost 99% (ms)</th></tr></thead>"
          "<tbody>";
  for (const ResolutionRow& row : r.resolutions) {
    const BinaryRates rates = rates_of(row.pooled.danger_vs_others());
    html << "<tr><td>" << row.width_px << "x" << row.height_px << "</td><td>" << row.pooled.frames()
         << "</td><td>" << fixed(rates.acc) << "</td><td>" << fixed(rates.tpr) << "</td><td>"
         << fixed(rates.fpr) << "</td><td>" << fixed(rates.ppv) << "</td><td>"
         << fixed(row.cost50_ms, 2) << "</td><td>" << fixed(row.cost99_ms, 2) << "</td></tr>";
  }
  html << "</tbody></table>";
}

void stereo_section(std::ostringstream& html, const EvalReport& r) {
  html << "<h2 id=\"stereo\">Stereo matching against ground truth</h2>";
  if (r.stereo.empty()) {
    html << "<p>No ground truth: add <code>--pair LEFT,RIGHT,GT,SCALE</code> (the Middlebury "
            "sets) or recordings with <code>ground_truth/disparity/</code>.</p>";
    return;
  }
  html << "<p>Over pixels with ground truth; bad 1 and 2 px and the mean error are over those "
          "with an estimate, density is the share that has one (Scharstein and Szeliski, "
          "IJCV 2002).</p><table><thead><tr><th>pair or scene</th><th>size</th><th>bad1</th>"
          "<th>bad2</th><th>MAE (px)</th><th>density</th></tr></thead><tbody>";
  for (const StereoRow& row : r.stereo) {
    html << "<tr><td>" << escape_xml(row.name) << "</td><td>" << row.width_px << "x"
         << row.height_px << "</td><td>" << fixed(row.bad1) << "</td><td>" << fixed(row.bad2)
         << "</td><td>" << fixed(row.mean_abs_error_px, 2) << "</td><td>" << fixed(row.density)
         << "</td></tr>";
  }
  html << "</tbody></table>";
}

void worst_section(std::ostringstream& html, const EvalReport& r) {
  html << "<h2 id=\"worst\">Worst frames</h2>";
  if (r.worst.empty()) {
    html << "<p>No frame was decided wrongly.</p>";
    return;
  }
  html << "<p>Wrong decisions, worst first (a missed drop-off decided safe, then a false "
          "danger on safe floor or an unreadable drop-off, then late or early warnings), one "
          "per event. Colour is disparity (warm = near) where the matcher found one; the lines "
          "are the first rows of the upper and lower bands; the border is the decision.</p>"
          "<div class=\"frames\">";
  for (const WorstFrame& w : r.worst) {
    // The frame's timestamp is its image's file name in the recording (mav0/cam0/data/).
    html << "<figure><img alt=\"" << escape_xml(w.scene) << " frame " << w.t_ns
         << "\" src=\"data:image/png;base64," << base64(w.png) << "\"><figcaption><b>"
         << escape_xml(w.scene) << "</b> frame " << w.t_ns << "<br>label " << to_string(w.label)
         << ", decided <b>" << to_string(w.decided)
         << "</b><br>below T_Gl: " << fixed(w.lower_share_below)
         << " of the lower band, below T_Gu: " << fixed(w.upper_share_below)
         << " of the upper</figcaption></figure>";
  }
  html << "</div>";
}

// Run by the browser: checks that every plot has a size, every curve a length and every
// image decoded, and says so at the foot of the page (tests read it back).
const char* const kPageCheck = R"(<script>
window.addEventListener('load', () => {
  const plots = [...document.querySelectorAll('svg.plot')];
  const drawn = plots.filter(p => p.getBoundingClientRect().width > 0).length;
  const curves = [...document.querySelectorAll('polyline.series')];
  const long = curves.filter(c => c.getTotalLength() > 0).length;
  const images = [...document.images];
  const decoded = images.filter(i => i.complete && i.naturalWidth > 0).length;
  const check = document.getElementById('page-check');
  const ok = drawn === plots.length && long === curves.length && decoded === images.length;
  check.dataset.ok = ok;
  check.textContent = `Page check: ${drawn} of ${plots.length} plots drawn, ${long} of ` +
      `${curves.length} curves drawn, ${decoded} of ${images.length} images decoded.`;
});
</script>)";

const char* const kStyle = R"(<style>
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1120px; color: #222; }
h1 { font-size: 1.5em; } h2 { border-bottom: 1px solid #ccc; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }
th { background: #f3f3f3; } caption { font-weight: bold; text-align: left; }
td.wrong, td.miss { background: #fde0dc; } td.told { background: #e8e8e8; } td.right { background: #e2f3dd; } td.zero { color: #aaa; }
.plots { display: flex; flex-wrap: wrap; gap: 12px; }
.confusions { display: flex; flex-wrap: wrap; gap: 18px; }
.frames { display: flex; flex-wrap: wrap; gap: 12px; }
figure { margin: 0; width: 330px; font-size: 0.85em; } figure img { width: 320px; }
code { background: #f3f3f3; padding: 0 0.2em; }
</style>)";

}  // namespace

std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* const digits =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = static_cast<std::uint32_t>(bytes[i]) << 16;
    v |= n > 1 ? static_cast<std::uint32_t>(bytes[i + 1]) << 8 : 0u;
    v |= n > 2 ? static_cast<std::uint32_t>(bytes[i + 2]) : 0u;
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += n > 1 ? digits[(v >> 6) & 63] : '=';
    out += n > 2 ? digits[v & 63] : '=';
  }
  return out;
}

std::string write_report(const std::string& dir, const EvalReport& r) {
  std::ostringstream html;
  html << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
          "<title>stepguard evaluation</title>"
       << kStyle << "</head><body><h1>stepguard evaluation</h1>";
  html << "<p><code>" << escape_xml(r.command) << "</code></p><p>Working resolution " << r.width_px
       << "x" << r.height_px << "; thresholds T_Gl "
       << fixed(r.params.camera_height_m + r.thresholds.lower.margin_m, 2) << " m, T_Rl "
       << fixed(r.thresholds.lower.ratio) << ", T_Gu "
       << fixed(r.params.camera_height_m + r.thresholds.upper.margin_m, 2) << " m, T_Ru "
       << fixed(r.thresholds.upper.ratio) << " (camera " << fixed(r.params.camera_height_m, 2)
       << " m above the floor). Measures as in descending-stairs-low-power-stereo, section "
          "5.1; an unknown decision counts as not danger.</p>";
  html << "<p><a href=\"#measures\">Measures</a> &middot; <a href=\"#curves\">Curves</a> &middot; "
          "<a href=\"#confusion\">Confusion matrices</a> &middot; <a href=\"#resolution\">"
          "Resolution study</a> &middot; <a href=\"#stereo\">Stereo matching</a> &middot; "
          "<a href=\"#robustness\">Robustness</a> &middot; "
          "<a href=\"#worst\">Worst frames</a></p>";

  html << "<h2 id=\"measures\">Measures</h2>";
  measures_table(html, r.groups);

  html << "<h2 id=\"curves\">Curves</h2><p>Each curve moves one threshold of the lower band "
          "(Algorithm 1) with the others as configured; the dot is the configured operating "
          "point. As in the paper's figures 15 and 16: (a) danger against every other frame, "
          "(b) danger against safe frames, warning frames left out.</p><h3>(a) danger vs "
          "others</h3>"
       << curve_plots(r, BinaryProblem::kDangerVsOthers, "others") << "<h3>(b) danger vs safe</h3>"
       << curve_plots(r, BinaryProblem::kDangerVsSafe, "safe");

  html << "<h2 id=\"confusion\">Confusion matrices</h2><div class=\"confusions\">";
  for (const NamedMatrix& m : r.groups) {
    confusion_table(html, {"group " + m.name, m.matrix, m.scenes});
  }
  for (const NamedMatrix& m : r.scenes) {
    confusion_table(html, m);
  }
  html << "</div>";
  resolution_section(html, r);
  stereo_section(html, r);
  robustness_section(html, r.robustness);
  worst_section(html, r);
  html << "<p id=\"page-check\" data-ok=\"false\">Page check: not run (scripts are off).</p>"
       << kPageCheck << "</body></html>\n";

  std::error_code error;
  std::filesystem::create_directories(dir, error);
  const std::string path = (std::filesystem::path(dir) / "index.html").string();
  write_file_atomically(path, html.str());
  return path;
}

}  // namespace stepguard
