#include "daemon/tools/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace stepguard {

namespace {

constexpr double kLeft = 62, kRight = 16, kTop = 30, kBottom = 48;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", std::abs(v) < 1e-12 ? 0.0 : v);
  return text;
}

// Round ticks: steps of 1, 2 or 5 times a power of ten, about six of them; decades on a
// log axis.
std::vector<std::pair<double, std::string>> automatic_ticks(const PlotAxis& axis) {
  std::vector<std::pair<double, std::string>> ticks;
  if (axis.log) {
    for (double d = std::pow(10.0, std::floor(std::log10(axis.min))); d <= axis.max * 1.0001;
         d *= 10.0) {
      if (d >= axis.min * 0.9999) {
        ticks.emplace_back(d, number(d));
      }
    }
    return ticks;
  }
  const double span = axis.max - axis.min;
  const double raw = span / 6.0;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  double step = decade;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * decade >= raw) {
      step = m * decade;
      break;
    }
  }
  for (double v = std::ceil(axis.min / step - 1e-9) * step; v <= axis.max + step * 1e-9;
       v += step) {
    ticks.emplace_back(v, number(v));
  }
  return ticks;
}

// Position along an axis as a share of its length, 0 at min.
double share(const PlotAxis& axis, double v) {
  if (axis.log) {
    return (std::log10(v) - std::log10(axis.min)) / (std::log10(axis.max) - std::log10(axis.min));
  }
  return (v - axis.min) / (axis.max - axis.min);
}

}  // namespace

std::string escape_xml(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string render_svg(const Plot& plot) {
  const double w = plot.width_px, h = plot.height_px;
  const double plot_w = w - kLeft - kRight, plot_h = h - kTop - kBottom;
  const auto px = [&](double x) { return kLeft + share(plot.x, x) * plot_w; };
  const auto py = [&](double y) { return kTop + (1.0 - share(plot.y, y)) * plot_h; };
  const std::string clip = "clip-" + plot.id;

  std::ostringstream svg;
  svg << "<svg class=\"plot\" width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 " << w
      << ' ' << h << "\" role=\"img\">"
      << "<title>" << escape_xml(plot.title) << "</title>"
      << "<defs><clipPath id=\"" << clip << "\"><rect x=\"" << kLeft << "\" y=\"" << kTop
      << "\" width=\"" << plot_w << "\" height=\"" << plot_h << "\"/></clipPath></defs>"
      << "<rect x=\"0\" y=\"0\" width=\"" << w << "\" height=\"" << h << "\" fill=\"#fff\"/>"
      << "<text x=\"" << w / 2 << "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\" "
      << "font-weight=\"bold\">" << escape_xml(plot.title) << "</text>";

  // Grid and tick labels.
  const auto x_ticks = plot.x.ticks.empty() ? automatic_ticks(plot.x) : plot.x.ticks;
  const auto y_ticks = plot.y.ticks.empty() ? automatic_ticks(plot.y) : plot.y.ticks;
  svg << "<g font-size=\"11\" fill=\"#333\">";
  for (const auto& [v, text] : x_ticks) {
    svg << "<line x1=\"" << px(v) << "\" y1=\"" << kTop << "\" x2=\"" << px(v) << "\" y2=\""
        << kTop + plot_h << "\" stroke=\"#e3e3e3\"/><text x=\"" << px(v) << "\" y=\""
        << kTop + plot_h + 15 << "\" text-anchor=\"middle\">" << escape_xml(text) << "</text>";
  }
  for (const auto& [v, text] : y_ticks) {
    svg << "<line x1=\"" << kLeft << "\" y1=\"" << py(v) << "\" x2=\"" << kLeft + plot_w
        << "\" y2=\"" << py(v) << "\" stroke=\"#e3e3e3\"/><text x=\"" << kLeft - 6 << "\" y=\""
        << py(v) + 4 << "\" text-anchor=\"end\">" << escape_xml(text) << "</text>";
  }
  svg << "</g><rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << plot_w << "\" height=\""
      << plot_h << "\" fill=\"none\" stroke=\"#555\"/>"
      << "<text x=\"" << kLeft + plot_w / 2 << "\" y=\"" << h - 10
      << "\" text-anchor=\"middle\" font-size=\"12\">" << escape_xml(plot.x.label) << "</text>"
      << "<text transform=\"translate(14," << kTop + plot_h / 2
      << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" << escape_xml(plot.y.label)
      << "</text>";

  for (const PlotMarker& m : plot.markers) {
    svg << "<g class=\"marker\"><line x1=\"" << px(m.x) << "\" y1=\"" << kTop << "\" x2=\""
        << px(m.x) << "\" y2=\"" << kTop + plot_h
        << "\" stroke=\"#d62728\" stroke-dasharray=\"2,3\"/><text x=\"" << px(m.x) + 4 << "\" y=\""
        << kTop + 12 << "\" font-size=\"11\" fill=\"#d62728\">" << escape_xml(m.label)
        << "</text></g>";
  }

  svg << "<g clip-path=\"url(#" << clip << ")\" fill=\"none\" stroke-width=\"2\">";
  for (const PlotSeries& s : plot.series) {
    std::ostringstream line;
    int open = 0;  // points in the open line
    const auto close = [&] {
      if (open >= 2) {
        svg << "<polyline class=\"series\" points=\"" << line.str() << "\" stroke=\"" << s.colour
            << "\"" << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>";
      }
      line.str("");
      open = 0;
    };
    for (const PlotSeries::Point& p : s.points) {
      if (std::isnan(p.x) || std::isnan(p.y) || (plot.x.log && p.x <= 0.0) ||
          (plot.y.log && p.y <= 0.0)) {
        close();
        continue;
      }
      line << (open > 0 ? " " : "") << number(px(p.x)) << ',' << number(py(p.y));
      ++open;
      if (s.markers) {
        svg << "<circle cx=\"" << px(p.x) << "\" cy=\"" << py(p.y) << "\" r=\"3\" fill=\""
            << s.colour << "\" stroke=\"none\"/>";
      }
    }
    close();
  }
  svg << "</g>";

  // Legend, inside the plot area at its right.
  std::size_t named = 0;
  for (const PlotSeries& s : plot.series) {
    named += s.name.empty() ? 0u : 1u;
  }
  double ly = plot.legend_at_bottom ? kTop + plot_h - 8 - 15.0 * (static_cast<double>(named) - 1.0)
                                    : kTop + 14;
  svg << "<g font-size=\"11\">";
  for (const PlotSeries& s : plot.series) {
    if (s.name.empty()) {
      continue;
    }
    const double lx = kLeft + plot_w - 190;
    svg << "<line x1=\"" << lx << "\" y1=\"" << ly - 4 << "\" x2=\"" << lx + 22 << "\" y2=\""
        << ly - 4 << "\" stroke=\"" << s.colour << "\" stroke-width=\"2\""
        << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/><text x=\"" << lx + 28 << "\" y=\""
        << ly << "\">" << escape_xml(s.name) << "</text>";
    ly += 15;
  }
  svg << "</g></svg>";
  return svg.str();
}

}  // namespace stepguard
