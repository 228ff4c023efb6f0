#include "daemon/tools/robustness_matrix.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "daemon/tools/eval_scene.h"
#include "daemon/tools/svg_plot.h"

namespace stepguard {

namespace {

// Issue 23's bar for an impaired rig.
constexpr double kRecallBar = 0.99;
constexpr double kFalseDangerBar = 0.01;
// A cell this unknown did not decide and said so: its frames are a fault the user hears
// ("calibration check needed", "cannot see"), not a false or a missed danger. Issue 23
// asks for exactly that where a rig cannot resolve the margin.
constexpr double kToldUnknown = 0.95;

enum class Verdict { kMeets, kMisses, kTold };

Verdict verdict(const RobustnessCell& c) {
  if (c.unknown() >= kToldUnknown && !(c.false_danger() > kFalseDangerBar)) {
    return Verdict::kTold;
  }
  const bool miss = !(c.danger_recall() >= kRecallBar) || c.false_danger() > kFalseDangerBar;
  return miss ? Verdict::kMisses : Verdict::kMeets;
}

double share(std::uint64_t part, std::uint64_t whole) {
  return whole ? static_cast<double>(part) / static_cast<double>(whole) : std::nan("");
}

std::uint64_t labelled(const ConfusionMatrix& m, DropOffState label) {
  std::uint64_t n = 0;
  for (const DropOffState p : {DropOffState::kUnknown, DropOffState::kSafe, DropOffState::kWarning,
                               DropOffState::kDanger}) {
    n += m.count(label, p);
  }
  return n;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, separator);) {
    parts.push_back(part);
  }
  return parts;
}

// A rate as text, "-" where it has no frames.
std::string rate(double v, int decimals, double scale = 1.0) {
  if (std::isnan(v)) {
    return "-";
  }
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", decimals, v * scale);
  return text;
}

}  // namespace

std::vector<ImpairedWalks> parse_impaired(const std::vector<std::string>& specs) {
  std::vector<ImpairedWalks> out;
  for (const std::string& spec : specs) {
    const std::size_t equals = spec.find('=');
    const std::vector<std::string> name =
        split(spec.substr(0, equals == std::string::npos ? 0 : equals), '/');
    if (equals == std::string::npos || name.size() < 2 || name.size() > 3 || name[0].empty() ||
        name[1].empty()) {
      throw std::invalid_argument("--impaired " + spec +
                                  ": expected AXIS/SEVERITY[/LABEL]=DIR[,DIR...]");
    }
    ImpairedWalks walks{name[0], name[1], name.size() == 3 ? name[2] : std::string(), {}};
    for (const std::string& dir : split(spec.substr(equals + 1), ',')) {
      if (!std::filesystem::is_directory(dir)) {
        throw std::invalid_argument("--impaired " + spec.substr(0, equals) + ": " + dir +
                                    ": not a folder");
      }
      walks.dirs.push_back(dir);
    }
    if (walks.dirs.empty()) {
      throw std::invalid_argument("--impaired " + spec + ": no recordings");
    }
    out.push_back(std::move(walks));
  }
  return out;
}

double RobustnessCell::danger_recall() const {
  return share(pooled.count(DropOffState::kDanger, DropOffState::kDanger),
               labelled(pooled, DropOffState::kDanger));
}

double RobustnessCell::false_danger() const {
  return share(pooled.count(DropOffState::kSafe, DropOffState::kDanger),
               labelled(pooled, DropOffState::kSafe));
}

double RobustnessCell::unknown() const {
  std::uint64_t n = 0;
  for (const DropOffState label :
       {DropOffState::kSafe, DropOffState::kWarning, DropOffState::kDanger}) {
    n += pooled.count(label, DropOffState::kUnknown);
  }
  return share(n, pooled.frames());
}

const RobustnessCell* RobustnessMatrix::cell(const std::string& axis,
                                             const std::string& severity) const {
  for (const RobustnessCell& c : cells) {
    if (c.walks.axis == axis && c.walks.severity == severity) {
      return &c;
    }
  }
  return nullptr;
}

RobustnessMatrix make_matrix(int width_px, int height_px, std::vector<RobustnessCell> cells) {
  RobustnessMatrix m;
  m.width_px = width_px;
  m.height_px = height_px;
  for (const RobustnessCell& c : cells) {
    if (std::find(m.axes.begin(), m.axes.end(), c.walks.axis) == m.axes.end()) {
      m.axes.push_back(c.walks.axis);
    }
  }
  // Columns in the order the rows with more than one severity give them, so that a
  // reference row of one cell (the ideal rig) does not decide it.
  for (const int pass : {0, 1}) {
    for (const RobustnessCell& c : cells) {
      const auto in_row = std::count_if(cells.begin(), cells.end(), [&](const RobustnessCell& o) {
        return o.walks.axis == c.walks.axis;
      });
      if ((pass == 0) != (in_row > 1)) {
        continue;
      }
      if (std::find(m.severities.begin(), m.severities.end(), c.walks.severity) ==
          m.severities.end()) {
        m.severities.push_back(c.walks.severity);
      }
    }
  }
  m.cells = std::move(cells);
  return m;
}

std::vector<RobustnessMatrix> run_robustness(const Config& config,
                                             const std::vector<ImpairedWalks>& walks,
                                             const std::vector<std::string>& resolutions) {
  std::vector<std::pair<int, int>> sizes;
  for (const std::string& spec : resolutions) {
    int width = 0, height = 0;
    char rest = 0;
    if (std::sscanf(spec.c_str(), "%dx%d%c", &width, &height, &rest) != 2 || width <= 0 ||
        height <= 0) {
      throw std::invalid_argument("--matrix-resolution " + spec + ": expected WxH");
    }
    sizes.emplace_back(width, height);
  }
  if (sizes.empty()) {
    sizes.emplace_back(config.rectifier.width_px, config.rectifier.height_px);
  }
  std::vector<RobustnessMatrix> matrices;
  for (const auto& [width, height] : sizes) {
    Config c = config;
    c.rectifier.width_px = width;
    c.rectifier.height_px = height;
    // A walk in several cells (the reference row's) runs once.
    std::map<std::string, ConfusionMatrix> runs;
    std::vector<RobustnessCell> cells;
    for (const ImpairedWalks& cell_walks : walks) {
      RobustnessCell cell{cell_walks, {}};
      for (const std::string& dir : cell_walks.dirs) {
        auto it = runs.find(dir);
        if (it == runs.end()) {
          it = runs.emplace(dir, evaluate_scene(c, dir, nullptr).matrix).first;
        }
        cell.pooled.add(it->second);
      }
      cells.push_back(std::move(cell));
    }
    matrices.push_back(make_matrix(width, height, std::move(cells)));
  }
  return matrices;
}

void print_matrix(const RobustnessMatrix& m) {
  std::printf(
      "\nrobustness matrix at %dx%d: danger recall / false danger %% (safe frames called "
      "danger) / unknown %%, per severity\n",
      m.width_px, m.height_px);
  std::printf("  %-16s", "impairment");
  for (const std::string& severity : m.severities) {
    std::printf(" | %-30s", severity.c_str());
  }
  std::printf("\n");
  for (const std::string& axis : m.axes) {
    std::printf("  %-16s", axis.c_str());
    for (const std::string& severity : m.severities) {
      const RobustnessCell* c = m.cell(axis, severity);
      if (c == nullptr) {
        std::printf(" | %-30s", "");
        continue;
      }
      const Verdict v = verdict(*c);
      const std::string text = c->walks.label + " " + rate(c->danger_recall(), 3) + " / " +
                               rate(c->false_danger(), 1, 100.0) + " / " +
                               rate(c->unknown(), 1, 100.0) +
                               (v == Verdict::kMisses ? " *"
                                : v == Verdict::kTold ? " !"
                                                      : "");
      std::printf(" | %-30s", text.c_str());
    }
    std::printf("\n");
  }
  std::printf(
      "  (* misses the bar: recall %.2f, false danger %.0f %%; ! undecided and told: %.0f %% "
      "or more unknown, a fault the user hears)\n",
      kRecallBar, kFalseDangerBar * 100.0, kToldUnknown * 100.0);
}

void json_matrix(std::FILE* out, const RobustnessMatrix& m) {
  const auto v = [](double x) { return std::isnan(x) ? -1.0 : x; };
  std::fprintf(out, "{\"width\":%d,\"height\":%d,\"cells\":[", m.width_px, m.height_px);
  for (std::size_t i = 0; i < m.cells.size(); ++i) {
    const RobustnessCell& c = m.cells[i];
    std::fprintf(out,
                 "%s{\"impairment\":\"%s\",\"severity\":\"%s\",\"label\":\"%s\",\"walks\":%zu,"
                 "\"frames\":%llu,\"danger_recall\":%.6f,\"false_danger\":%.6f,\"unknown\":%.6f}",
                 i ? "," : "", c.walks.axis.c_str(), c.walks.severity.c_str(),
                 c.walks.label.c_str(), c.walks.dirs.size(),
                 static_cast<unsigned long long>(c.pooled.frames()), v(c.danger_recall()),
                 v(c.false_danger()), v(c.unknown()));
  }
  std::fprintf(out, "]}");
}

void robustness_section(std::ostringstream& html, const std::vector<RobustnessMatrix>& matrices) {
  if (matrices.empty()) {
    return;
  }
  html << "<h2 id=\"robustness\">Robustness on impaired rigs</h2><p>The walks rendered "
          "through a rig that is not the ideal one (stepguard-scenegen --impair): each cell "
          "gives danger recall, false danger (safe frames called danger) and the share of "
          "frames left unknown, its walks' frames pooled. Marked cells miss the bar of "
          "recall "
       << kRecallBar << " and false danger " << kFalseDangerBar * 100.0 << " %; grey cells left "
       << kToldUnknown * 100.0
       << " % or more of their frames unknown and said so (a fault the user hears), as a rig "
          "that cannot resolve the drop-off margin must.</p>";
  for (const RobustnessMatrix& m : matrices) {
    html << "<h3>" << m.width_px << "&times;" << m.height_px
         << "</h3><table><tr><th>impairment</th>";
    for (const std::string& severity : m.severities) {
      html << "<th>" << escape_xml(severity) << "</th>";
    }
    html << "</tr>";
    for (const std::string& axis : m.axes) {
      html << "<tr><td>" << escape_xml(axis) << "</td>";
      for (const std::string& severity : m.severities) {
        const RobustnessCell* c = m.cell(axis, severity);
        if (c == nullptr) {
          html << "<td></td>";
          continue;
        }
        const Verdict v = verdict(*c);
        html << "<td"
             << (v == Verdict::kMisses ? " class=\"miss\""
                 : v == Verdict::kTold ? " class=\"told\""
                                       : "")
             << ">" << escape_xml(c->walks.label) << "<br>recall " << rate(c->danger_recall(), 3)
             << "<br>false danger " << rate(c->false_danger(), 1, 100.0) << " %<br>unknown "
             << rate(c->unknown(), 1, 100.0) << " %</td>";
      }
      html << "</tr>";
    }
    html << "</table>";
  }
}

}  // namespace stepguard
