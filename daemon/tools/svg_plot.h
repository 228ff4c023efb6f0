#pragma once

#include <string>
#include <utility>
#include <vector>

namespace stepguard {

// One axis of a plot. Without ticks, round ones are chosen; a log axis needs min > 0.
struct PlotAxis {
  std::string label;
  double min = 0.0;
  double max = 1.0;
  bool log = false;
  std::vector<std::pair<double, std::string>> ticks;  // value, text; empty = automatic
};

// A named line through points; a NaN coordinate breaks the line.
struct PlotSeries {
  struct Point {
    double x = 0.0, y = 0.0;
  };
  std::string name;
  std::vector<Point> points;
  std::string colour = "#1f77b4";
  bool markers = false;  // a dot at each point
  bool dashed = false;
};

// A vertical line at one x, labelled (the configured threshold, say).
struct PlotMarker {
  double x = 0.0;
  std::string label;
};

// A line plot: axes, series, markers and a legend.
struct Plot {
  std::string id;  // unique in the page: names the plot's clip path
  std::string title;
  PlotAxis x, y;
  std::vector<PlotSeries> series;
  std::vector<PlotMarker> markers;
  bool legend_at_bottom = false;  // bottom right, clear of a ROC curve; else top right
  int width_px = 520;
  int height_px = 380;
};

// The plot as an inline SVG element (no script, no external reference), each run of two or
// more points of a series a <polyline class="series">, clipped to the plot area.
std::string render_svg(const Plot& plot);

// Text escaped for HTML and SVG content and attributes.
std::string escape_xml(const std::string& text);

}  // namespace stepguard
