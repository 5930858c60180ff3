// A minimal SVG writer in pixel coordinates (y down), for the evaluation report. Host code.
#pragma once

#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace hybridloc::carmen {

class Svg {
 public:
  Svg(double width_px, double height_px);

  void rect(double x, double y, double w, double h, const std::string& fill,
            const std::string& stroke = "none", double stroke_px = 1.0);
  void line(double x1, double y1, double x2, double y2, const std::string& stroke, double stroke_px = 1.0,
            const std::string& dash = "");
  void polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke,
                double stroke_px = 1.5);
  void circle(double x, double y, double radius, const std::string& fill, double opacity = 1.0);
  void text(double x, double y, const std::string& s, double size_px = 11.0,
            const std::string& anchor = "start", const std::string& fill = "#222");

  std::string str() const;
  bool save(const std::string& path, std::string* error) const;

 private:
  double width_px_;
  double height_px_;
  std::ostringstream body_;
};

// Escapes &, <, >, " for XML text and attributes.
std::string xml_escape(const std::string& s);

}  // namespace hybridloc::carmen
