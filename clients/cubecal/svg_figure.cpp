#include "svg_figure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "lsm9ds0/decode.hpp"

namespace cubed::cubecal {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kPanelW = 480, kPanelH = 340, kMargin = 80;

// One panel's data → pixel mapping.
struct Axes {
  double x0, y0;  // panel origin (top left), px
  double xmin, xmax, ymin, ymax;
  double px(double x) const { return x0 + kMargin + (x - xmin) / (xmax - xmin) * (kPanelW - 1.5 * kMargin); }
  double py(double y) const { return y0 + kPanelH - kMargin - (y - ymin) / (ymax - ymin) * (kPanelH - 1.8 * kMargin); }
};

// Tick text: whole numbers for LSB-sized values, three digits for degrees.
std::string tick(double v) { return std::fabs(v) >= 100 ? fmt::format("{:.0f}", v) : fmt::format("{:.3g}", v); }

void frame(std::string& svg, const Axes& ax, const std::string& title, const std::string& xl, const std::string& yl) {
  svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="none" stroke="#000"/>)" "\n",
                     ax.px(ax.xmin), ax.py(ax.ymax), ax.px(ax.xmax) - ax.px(ax.xmin), ax.py(ax.ymin) - ax.py(ax.ymax));
  for (int i = 0; i <= 4; ++i) {
    const double x = ax.xmin + (ax.xmax - ax.xmin) * i / 4.0;
    const double y = ax.ymin + (ax.ymax - ax.ymin) * i / 4.0;
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="middle">{}</text>)" "\n",
                       ax.px(x), ax.py(ax.ymin) + 15, tick(x));
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="end">{}</text>)" "\n",
                       ax.px(ax.xmin) - 4, ax.py(y) + 4, tick(y));
    svg += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#ddd"/>)" "\n",
                       ax.px(ax.xmin), ax.py(y), ax.px(ax.xmax), ax.py(y));
  }
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="13" text-anchor="middle">{}</text>)" "\n",
                     (ax.px(ax.xmin) + ax.px(ax.xmax)) / 2, ax.y0 + 20, title);
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="12" text-anchor="middle">{}</text>)" "\n",
                     (ax.px(ax.xmin) + ax.px(ax.xmax)) / 2, ax.py(ax.ymin) + 32, xl);
  svg += fmt::format(R"svg(<text x="{:.1f}" y="{:.1f}" font-size="12" text-anchor="middle" transform="rotate(-90 {:.1f} {:.1f})">{}</text>)svg" "\n",
                     ax.x0 + 14, (ax.py(ax.ymin) + ax.py(ax.ymax)) / 2, ax.x0 + 14, (ax.py(ax.ymin) + ax.py(ax.ymax)) / 2, yl);
}

void legend(std::string& svg, const Axes& ax, int row, const std::string& color, const std::string& text) {
  const double x = ax.px(ax.xmin) + 8, y = ax.py(ax.ymax) + 14 + 14 * row;
  svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="10" height="10" fill="{}"/>)"
                     R"(<text x="{:.1f}" y="{:.1f}" font-size="11">{}</text>)" "\n",
                     x, y - 9, color, x + 14, y, text);
}

void span(double v, double& lo, double& hi) {
  lo = std::min(lo, v);
  hi = std::max(hi, v);
}

void pad(double& lo, double& hi) {
  const double d = hi > lo ? 0.08 * (hi - lo) : 1.0;
  lo -= d;
  hi += d;
}

}  // namespace

void write_fit_svg(const std::string& path, const std::vector<offline::PoseRecording>& poses,
                   const offline::PoseFit& fit, const std::vector<PoseErrors>& errors) {
  static constexpr const char* kColors[4] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  std::string svg = fmt::format(R"(<svg xmlns="http://www.w3.org/2000/svg" width="{:.0f}" height="{:.0f}" font-family="sans-serif">)" "\n"
                                R"(<rect width="100%" height="100%" fill="#fff"/>)" "\n", 2 * kPanelW, kPanelH);
  // Left: raw means (LSB) and the fitted lines raw(phi) = (f_true(phi) − c)/k / LSB.
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const offline::PoseRecording& p : poses) span(p.phi_rad * kRadToDeg, xmin, xmax);
  for (const offline::PoseStats& st : fit.stats) {
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 2; ++a) span(st.accel[s][a].mean / lsm9ds0::kAccelMps2PerLsb, ymin, ymax);
    }
  }
  pad(xmin, xmax);
  pad(ymin, ymax);
  const Axes left{0, 0, xmin, xmax, ymin, ymax};
  frame(svg, left, "Raw mean per pose and fitted line", "pose angle phi, deg", "raw mean, LSB");
  for (std::size_t s = 0; s < 2; ++s) {
    for (std::size_t a = 0; a < 2; ++a) {
      const char* color = kColors[2 * s + a];
      const offline::AxisLineFit& line = fit.accel[s][a];
      std::string points;
      for (int i = 0; i <= 60; ++i) {
        const double phi_deg = xmin + (xmax - xmin) * i / 60.0;
        const double f = offline::rest_specific_force(a, phi_deg / kRadToDeg, fit.theta_used_rad, fit.g_mps2);
        const double raw = (f - line.c) / line.k / lsm9ds0::kAccelMps2PerLsb;
        if (raw >= ymin && raw <= ymax) points += fmt::format("{:.1f},{:.1f} ", left.px(phi_deg), left.py(raw));
      }
      svg += fmt::format(R"(<polyline points="{}" fill="none" stroke="{}" stroke-width="1.5"/>)" "\n", points, color);
      for (std::size_t p = 0; p < poses.size(); ++p) {
        svg += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="4" fill="{}"/>)" "\n", left.px(poses[p].phi_rad * kRadToDeg),
                           left.py(fit.stats[p].accel[s][a].mean / lsm9ds0::kAccelMps2PerLsb), color);
      }
      legend(svg, left, static_cast<int>(2 * s + a), color, fmt::format("sensor{} {}", s + 1, "xy"[a]));
    }
  }

  // Right: angle error per pose, mean ± one standard deviation, three series side by side.
  double emin = 1e300, emax = -1e300;
  for (const PoseErrors& e : errors) {
    for (const AngleError* a : {&e.before, &e.after}) {
      span(a->mean_deg - a->stddev_deg, emin, emax);
      span(a->mean_deg + a->stddev_deg, emin, emax);
    }
  }
  span(0.0, emin, emax);
  pad(emin, emax);
  const Axes right{kPanelW, 0, xmin, xmax, emin, emax};
  frame(svg, right, "Angle error per pose", "pose angle phi, deg", "phi - pose, deg (mean, 1 sd)");
  const double dx = 0.012 * (xmax - xmin);
  struct Which {
    const char* name;
    const char* color;
    double offset;
    double AngleError::*mean;
    double AngleError::*sd;
    bool after;
  };
  const Which which[3] = {{"before (datasheet, signs)", "#d62728", -dx, &AngleError::mean_deg, &AngleError::stddev_deg, false},
                          {"after the fit", "#1f77b4", 0, &AngleError::mean_deg, &AngleError::stddev_deg, true},
                          {"after, n = 5 moving average", "#2ca02c", dx, &AngleError::ma5_mean_deg, &AngleError::ma5_stddev_deg, true}};
  for (int w = 0; w < 3; ++w) {
    for (std::size_t p = 0; p < poses.size() && p < errors.size(); ++p) {
      const AngleError& e = which[w].after ? errors[p].after : errors[p].before;
      const double x = right.px(poses[p].phi_rad * kRadToDeg + which[w].offset);
      const double m = e.*which[w].mean, sd = e.*which[w].sd;
      svg += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="{}"/>)"
                         R"(<circle cx="{:.1f}" cy="{:.1f}" r="3.5" fill="{}"/>)" "\n",
                         x, right.py(m - sd), x, right.py(m + sd), which[w].color, x, right.py(m), which[w].color);
    }
    legend(svg, right, w, which[w].color, which[w].name);
  }
  svg += "</svg>\n";
  std::ofstream out(path, std::ios::trunc);
  if (!out || !(out << svg)) throw std::runtime_error(fmt::format("{}: cannot write the SVG plot", path));
}

}  // namespace cubed::cubecal
