// The SVG writer of the host reports (host_sim's figures, the map tool's drawing, hybridloc-carmen's
// report): one element builder (SvgTag: attributes in the order given, coordinates with one
// decimal), one document frame, one escape, one save; two canvases over them: SvgCanvas draws in
// world millimetres (y up), SvgPixelCanvas in pixels (y down). Host code.
#pragma once

#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace hybridloc::sim {

// Escapes &, <, > and " for XML text and attributes.
std::string xml_escape(const std::string& s);

// One element: SvgTag("line").num("x1", 10).text_attr("stroke", "#000").close() is
// `<line x1="10.0" stroke="#000"/>` and a newline.
class SvgTag {
 public:
  explicit SvgTag(const char* name);
  SvgTag& num(const char* key, double v);                    // fixed, one decimal
  SvgTag& plain(const char* key, double v);                  // the stream's default format
  SvgTag& text_attr(const char* key, const std::string& v);  // as it is
  std::string close() const;                                 // an empty element
  std::string text(const std::string& content) const;        // content escaped, then </name>

 private:
  std::string name_;
  std::ostringstream o_;
};

// The document: the svg element (width, height and viewBox of the size), `background` (an element,
// e.g. the white page), then `body`.
std::string svg_document(double width_px, double height_px, const std::string& background,
                         const std::string& body);
// Writes `content` to `path`; false with the reason in *error (when given) otherwise.
bool save_svg(const std::string& path, const std::string& content, std::string* error);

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
  std::string body_;
  std::string title_;
};

// A drawing in pixel coordinates (y down).
class SvgPixelCanvas {
 public:
  SvgPixelCanvas(double width_px, double height_px);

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
  std::string body_;
};

// A histogram as a standalone SVG group: values, bin edges from lo to hi.
std::string svg_histogram(const double* values, int count, double lo, double hi, int bins,
                          const std::string& title, const std::string& unit, double x_px, double y_px,
                          double w_px, double h_px);

}  // namespace hybridloc::sim
