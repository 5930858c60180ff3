#include "hybridloc/sim/svg.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <vector>

namespace hybridloc::sim {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else
      out += c;
  }
  return out;
}

SvgCanvas::SvgCanvas(double x0_mm, double y0_mm, double x1_mm, double y1_mm, double width_px,
                     const std::string& title)
    : x0_(x0_mm), y0_(y1_mm), width_px_(width_px), title_(title) {
  scale_ = width_px / std::max(1.0, x1_mm - x0_mm);
  top_px_ = title.empty() ? 0.0 : 24.0;
  height_px_ = (y1_mm - y0_mm) * scale_ + top_px_;
  body_ << std::fixed << std::setprecision(1);
}

double SvgCanvas::px(double x_mm) const {
  return (x_mm - x0_) * scale_;
}
double SvgCanvas::py(double y_mm) const {
  return (y0_ - y_mm) * scale_ + top_px_;
}

void SvgCanvas::polygon(const double* xy_mm, int count, const std::string& fill, const std::string& stroke,
                        double stroke_px, double opacity) {
  body_ << "<polygon points=\"";
  for (int i = 0; i < count; ++i) body_ << px(xy_mm[2 * i]) << ',' << py(xy_mm[2 * i + 1]) << ' ';
  body_ << "\" fill=\"" << fill << "\" stroke=\"" << stroke << "\" stroke-width=\"" << stroke_px
        << "\" fill-opacity=\"" << opacity << "\"/>\n";
}

void SvgCanvas::line(double xa, double ya, double xb, double yb, const std::string& stroke,
                     double stroke_px) {
  body_ << "<line x1=\"" << px(xa) << "\" y1=\"" << py(ya) << "\" x2=\"" << px(xb) << "\" y2=\"" << py(yb)
        << "\" stroke=\"" << stroke << "\" stroke-width=\"" << stroke_px << "\"/>\n";
}

void SvgCanvas::circle(double x, double y, double radius_px, const std::string& fill,
                       const std::string& stroke, double opacity) {
  body_ << "<circle cx=\"" << px(x) << "\" cy=\"" << py(y) << "\" r=\"" << radius_px << "\" fill=\"" << fill
        << "\" stroke=\"" << stroke << "\" fill-opacity=\"" << opacity << "\"/>\n";
}

void SvgCanvas::arrow(double x, double y, double theta_rad, double length_px, const std::string& stroke,
                      double stroke_px) {
  const double l = length_px / scale_;
  const double xe = x + l * std::cos(theta_rad), ye = y + l * std::sin(theta_rad);
  line(x, y, xe, ye, stroke, stroke_px);
  const double h = 0.35 * l;
  line(xe, ye, xe - h * std::cos(theta_rad - 0.5), ye - h * std::sin(theta_rad - 0.5), stroke, stroke_px);
  line(xe, ye, xe - h * std::cos(theta_rad + 0.5), ye - h * std::sin(theta_rad + 0.5), stroke, stroke_px);
}

void SvgCanvas::text(double x, double y, const std::string& s, double size_px, const std::string& fill,
                     const std::string& anchor) {
  text_px(px(x), py(y), s, size_px, fill, anchor);
}

void SvgCanvas::text_px(double x, double y, const std::string& s, double size_px, const std::string& fill,
                        const std::string& anchor) {
  body_ << "<text x=\"" << x << "\" y=\"" << y << "\" font-size=\"" << size_px
        << "\" font-family=\"sans-serif\" fill=\"" << fill << "\" text-anchor=\"" << anchor << "\">"
        << xml_escape(s) << "</text>\n";
}

void SvgCanvas::rect_px(double x, double y, double w, double h, const std::string& fill,
                        const std::string& stroke) {
  body_ << "<rect x=\"" << x << "\" y=\"" << y << "\" width=\"" << w << "\" height=\"" << h << "\" fill=\""
        << fill << "\" stroke=\"" << stroke << "\"/>\n";
}

std::string SvgCanvas::str() const {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_px_ << "\" height=\"" << height_px_
    << "\" viewBox=\"0 0 " << width_px_ << ' ' << height_px_ << "\">\n";
  o << "<rect x=\"0\" y=\"0\" width=\"" << width_px_ << "\" height=\"" << height_px_
    << "\" fill=\"white\"/>\n";
  if (!title_.empty()) {
    o << "<text x=\"" << width_px_ / 2 << "\" y=\"17\" font-size=\"14\" font-family=\"sans-serif\" "
      << "text-anchor=\"middle\" fill=\"#000\">" << xml_escape(title_) << "</text>\n";
  }
  o << body_.str() << "</svg>\n";
  return o.str();
}

bool SvgCanvas::save(const std::string& path, std::string* error) const {
  std::ofstream f(path);
  if (!f) {
    if (error) *error = "cannot write " + path;
    return false;
  }
  f << str();
  if (f) f.close();  // a full disk shows here, not before
  if (!f) {
    if (error) *error = "cannot write " + path;
    return false;
  }
  return true;
}

std::string svg_histogram(const double* values, int count, double lo, double hi, int bins,
                          const std::string& title, const std::string& unit, double x_px, double y_px,
                          double w_px, double h_px) {
  std::vector<int> hist(static_cast<std::size_t>(bins), 0);
  int over = 0;
  for (int i = 0; i < count; ++i) {
    const double v = values[i];
    if (v >= hi) {
      ++over;
      continue;
    }
    int b = static_cast<int>(std::floor((v - lo) / (hi - lo) * bins));
    b = std::clamp(b, 0, bins - 1);
    ++hist[static_cast<std::size_t>(b)];
  }
  const int peak = std::max(1, *std::max_element(hist.begin(), hist.end()));
  std::ostringstream o;
  o << std::fixed << std::setprecision(1);
  const double plot_h = h_px - 40.0, base = y_px + 20.0 + plot_h, bw = w_px / bins;
  o << "<text x=\"" << x_px + w_px / 2 << "\" y=\"" << y_px + 14
    << "\" font-size=\"12\" font-family=\"sans-serif\" "
    << "text-anchor=\"middle\">" << xml_escape(title) << "</text>\n";
  for (int b = 0; b < bins; ++b) {
    const double hh = plot_h * hist[static_cast<std::size_t>(b)] / peak;
    o << "<rect x=\"" << x_px + b * bw << "\" y=\"" << base - hh << "\" width=\"" << bw * 0.9
      << "\" height=\"" << hh << "\" fill=\"#4a7ab7\"/>\n";
  }
  o << "<line x1=\"" << x_px << "\" y1=\"" << base << "\" x2=\"" << x_px + w_px << "\" y2=\"" << base
    << "\" stroke=\"#000\"/>\n";
  for (int t = 0; t <= 4; ++t) {
    const double v = lo + (hi - lo) * t / 4.0;
    o << "<text x=\"" << x_px + w_px * t / 4.0 << "\" y=\"" << base + 14 << "\" font-size=\"10\" "
      << "font-family=\"sans-serif\" text-anchor=\"middle\">" << std::setprecision(1) << v << "</text>\n";
  }
  o << "<text x=\"" << x_px + w_px << "\" y=\"" << base + 28
    << "\" font-size=\"10\" font-family=\"sans-serif\" "
    << "text-anchor=\"end\">" << xml_escape(unit) << " (peak " << peak
    << (over ? ", " + std::to_string(over) + " beyond" : "") << ")</text>\n";
  return o.str();
}

}  // namespace hybridloc::sim
