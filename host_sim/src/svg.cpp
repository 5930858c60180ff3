#include "hybridloc/sim/svg.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <vector>

namespace hybridloc::sim {

namespace {

std::string fixed1(double v) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << v;
  return o.str();
}

// "x,y x,y " with one decimal.
template <typename Point>
std::string point_list(const std::vector<Point>& points) {
  std::string s;
  for (const Point& p : points) s += fixed1(p.first) + ',' + fixed1(p.second) + ' ';
  return s;
}

// A rect's position, size, fill and stroke; the caller may add attributes.
SvgTag rect_tag(double x, double y, double w, double h, const std::string& fill, const std::string& stroke) {
  SvgTag t("rect");
  t.num("x", x).num("y", y).num("width", w).num("height", h);
  t.text_attr("fill", fill).text_attr("stroke", stroke);
  return t;
}

// A line from (x1, y1) to (x2, y2) with its stroke; the caller may add attributes.
SvgTag line_tag(double x1, double y1, double x2, double y2, const std::string& stroke, double stroke_px) {
  SvgTag t("line");
  t.num("x1", x1).num("y1", y1).num("x2", x2).num("y2", y2);
  t.text_attr("stroke", stroke).num("stroke-width", stroke_px);
  return t;
}

}  // namespace

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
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
      default:
        out += c;
    }
  }
  return out;
}

SvgTag::SvgTag(const char* name) : name_(name) {
  o_ << '<' << name_;
}

SvgTag& SvgTag::num(const char* key, double v) {
  o_ << ' ' << key << "=\"" << fixed1(v) << '"';
  return *this;
}

SvgTag& SvgTag::plain(const char* key, double v) {
  o_ << ' ' << key << "=\"" << v << '"';
  return *this;
}

SvgTag& SvgTag::text_attr(const char* key, const std::string& v) {
  o_ << ' ' << key << "=\"" << v << '"';
  return *this;
}

std::string SvgTag::close() const {
  return o_.str() + "/>\n";
}

std::string SvgTag::text(const std::string& content) const {
  return o_.str() + '>' + xml_escape(content) + "</" + name_ + ">\n";
}

std::string svg_document(double width_px, double height_px, const std::string& background,
                         const std::string& body) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fixed1(width_px) + "\" height=\"" +
         fixed1(height_px) + "\" viewBox=\"0 0 " + fixed1(width_px) + ' ' + fixed1(height_px) + "\">\n" +
         background + body + "</svg>\n";
}

bool save_svg(const std::string& path, const std::string& content, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  if (f) f << content;
  if (f) f.close();  // a full disk shows here, not before
  if (!f) {
    if (error) *error = "cannot write " + path;
    return false;
  }
  return true;
}

SvgCanvas::SvgCanvas(double x0_mm, double y0_mm, double x1_mm, double y1_mm, double width_px,
                     const std::string& title)
    : x0_(x0_mm), y0_(y1_mm), width_px_(width_px), title_(title) {
  scale_ = width_px / std::max(1.0, x1_mm - x0_mm);
  top_px_ = title.empty() ? 0.0 : 24.0;
  height_px_ = (y1_mm - y0_mm) * scale_ + top_px_;
}

double SvgCanvas::px(double x_mm) const {
  return (x_mm - x0_) * scale_;
}
double SvgCanvas::py(double y_mm) const {
  return (y0_ - y_mm) * scale_ + top_px_;
}

void SvgCanvas::polygon(const double* xy_mm, int count, const std::string& fill, const std::string& stroke,
                        double stroke_px, double opacity) {
  std::vector<std::pair<double, double>> points;
  for (int i = 0; i < count; ++i) points.emplace_back(px(xy_mm[2 * i]), py(xy_mm[2 * i + 1]));
  body_ += SvgTag("polygon")
               .text_attr("points", point_list(points))
               .text_attr("fill", fill)
               .text_attr("stroke", stroke)
               .num("stroke-width", stroke_px)
               .num("fill-opacity", opacity)
               .close();
}

void SvgCanvas::line(double xa, double ya, double xb, double yb, const std::string& stroke,
                     double stroke_px) {
  body_ += line_tag(px(xa), py(ya), px(xb), py(yb), stroke, stroke_px).close();
}

void SvgCanvas::circle(double x, double y, double radius_px, const std::string& fill,
                       const std::string& stroke, double opacity) {
  body_ += SvgTag("circle")
               .num("cx", px(x))
               .num("cy", py(y))
               .num("r", radius_px)
               .text_attr("fill", fill)
               .text_attr("stroke", stroke)
               .num("fill-opacity", opacity)
               .close();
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
  body_ += SvgTag("text")
               .num("x", x)
               .num("y", y)
               .num("font-size", size_px)
               .text_attr("font-family", "sans-serif")
               .text_attr("fill", fill)
               .text_attr("text-anchor", anchor)
               .text(s);
}

void SvgCanvas::rect_px(double x, double y, double w, double h, const std::string& fill,
                        const std::string& stroke) {
  body_ += rect_tag(x, y, w, h, fill, stroke).close();
}

std::string SvgCanvas::str() const {
  const std::string page = SvgTag("rect")
                               .text_attr("x", "0")
                               .text_attr("y", "0")
                               .num("width", width_px_)
                               .num("height", height_px_)
                               .text_attr("fill", "white")
                               .close();
  std::string title;
  if (!title_.empty()) {
    title = SvgTag("text")
                .num("x", width_px_ / 2)
                .text_attr("y", "17")
                .text_attr("font-size", "14")
                .text_attr("font-family", "sans-serif")
                .text_attr("text-anchor", "middle")
                .text_attr("fill", "#000")
                .text(title_);
  }
  return svg_document(width_px_, height_px_, page, title + body_);
}

bool SvgCanvas::save(const std::string& path, std::string* error) const {
  return save_svg(path, str(), error);
}

SvgPixelCanvas::SvgPixelCanvas(double width_px, double height_px)
    : width_px_(width_px), height_px_(height_px) {}

void SvgPixelCanvas::rect(double x, double y, double w, double h, const std::string& fill,
                          const std::string& stroke, double stroke_px) {
  body_ += rect_tag(x, y, w, h, fill, stroke).num("stroke-width", stroke_px).close();
}

void SvgPixelCanvas::line(double x1, double y1, double x2, double y2, const std::string& stroke,
                          double stroke_px, const std::string& dash) {
  SvgTag t = line_tag(x1, y1, x2, y2, stroke, stroke_px);
  if (!dash.empty()) t.text_attr("stroke-dasharray", dash);
  body_ += t.close();
}

void SvgPixelCanvas::polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke,
                              double stroke_px) {
  body_ += SvgTag("polyline")
               .text_attr("fill", "none")
               .text_attr("stroke", stroke)
               .num("stroke-width", stroke_px)
               .text_attr("points", point_list(points))
               .close();
}

void SvgPixelCanvas::circle(double x, double y, double radius, const std::string& fill, double opacity) {
  SvgTag t("circle");
  t.num("cx", x).num("cy", y).num("r", radius).text_attr("fill", fill);
  if (opacity < 1.0) t.plain("fill-opacity", opacity);
  body_ += t.close();
}

void SvgPixelCanvas::text(double x, double y, const std::string& s, double size_px, const std::string& anchor,
                          const std::string& fill) {
  body_ += SvgTag("text")
               .num("x", x)
               .num("y", y)
               .text_attr("font-family", "sans-serif")
               .num("font-size", size_px)
               .text_attr("text-anchor", anchor)
               .text_attr("fill", fill)
               .text(s);
}

std::string SvgPixelCanvas::str() const {
  return svg_document(width_px_, height_px_, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
                      body_);
}

bool SvgPixelCanvas::save(const std::string& path, std::string* error) const {
  return save_svg(path, str(), error);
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
