// A tiny SVG writer for the reports: world-frame drawing in millimetres mapped
// to pixels, y up. Host code.
#pragma once

#include <sstream>
#include <string>

namespace hybridloc::sim {

class SvgCanvas {
 public:
  // The drawing shows world x in [x0, x1] and y in [y0, y1] (mm), scaled to
  // width_px; an optional title band on top.
  SvgCanvas(double x0_mm, double y0_mm, double x1_mm, double y1_mm, double width_px,
            const std::string& title);

  void polygon(const double* xy_mm, int count, const std::string& fill, const std::string& stroke,
               double stroke_px = 1.0, double opacity = 1.0);
  void line(double xa, double ya, double xb, double yb, const std::string& stroke, double stroke_px = 1.0);
  void circle(double x, double y, double radius_px, const std::string& fill,
              const std::string& stroke = "none", double opacity = 1.0);
  // An arrow from (x, y) along theta, length in px.
  void arrow(double x, double y, double theta_rad, double length_px, const std::string& stroke,
             double stroke_px = 1.5);
  void text(double x, double y, const std::string& s, double size_px = 11.0, const std::string& fill = "#222",
            const std::string& anchor = "middle");
  // Text at pixel coordinates (legends).
  void text_px(double px, double py, const std::string& s, double size_px = 11.0,
               const std::string& fill = "#222", const std::string& anchor = "start");
  void rect_px(double px, double py, double w, double h, const std::string& fill,
               const std::string& stroke = "none");

  double width_px() const { return width_px_; }
  double height_px() const { return height_px_; }
  std::string str() const;
  bool save(const std::string& path, std::string* error) const;

 private:
  double px(double x_mm) const;
  double py(double y_mm) const;

  double x0_, y0_, scale_, width_px_, height_px_, top_px_;
  std::ostringstream body_;
  std::string title_;
};

// A histogram as a standalone SVG group: values, bin edges from lo to hi.
std::string svg_histogram(const double* values, int count, double lo, double hi, int bins,
                          const std::string& title, const std::string& unit, double x_px, double y_px,
                          double w_px, double h_px);

// Escapes &, <, > for SVG/XML text.
std::string xml_escape(const std::string& s);

}  // namespace hybridloc::sim
