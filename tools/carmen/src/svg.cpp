#include "hybridloc/carmen/svg.h"

#include <fstream>

namespace hybridloc::carmen {

namespace {

std::string num(double v) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << v;
  return o.str();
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

Svg::Svg(double width_px, double height_px) : width_px_(width_px), height_px_(height_px) {}

void Svg::rect(double x, double y, double w, double h, const std::string& fill, const std::string& stroke,
               double stroke_px) {
  body_ << "<rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(w) << "\" height=\""
        << num(h) << "\" fill=\"" << fill << "\" stroke=\"" << stroke << "\" stroke-width=\""
        << num(stroke_px) << "\"/>\n";
}

void Svg::line(double x1, double y1, double x2, double y2, const std::string& stroke, double stroke_px,
               const std::string& dash) {
  body_ << "<line x1=\"" << num(x1) << "\" y1=\"" << num(y1) << "\" x2=\"" << num(x2) << "\" y2=\"" << num(y2)
        << "\" stroke=\"" << stroke << "\" stroke-width=\"" << num(stroke_px) << "\"";
  if (!dash.empty()) body_ << " stroke-dasharray=\"" << dash << "\"";
  body_ << "/>\n";
}

void Svg::polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke,
                   double stroke_px) {
  body_ << "<polyline fill=\"none\" stroke=\"" << stroke << "\" stroke-width=\"" << num(stroke_px)
        << "\" points=\"";
  for (const auto& p : points) body_ << num(p.first) << "," << num(p.second) << " ";
  body_ << "\"/>\n";
}

void Svg::circle(double x, double y, double radius, const std::string& fill, double opacity) {
  body_ << "<circle cx=\"" << num(x) << "\" cy=\"" << num(y) << "\" r=\"" << num(radius) << "\" fill=\""
        << fill << "\"";
  if (opacity < 1.0) body_ << " fill-opacity=\"" << opacity << "\"";
  body_ << "/>\n";
}

void Svg::text(double x, double y, const std::string& s, double size_px, const std::string& anchor,
               const std::string& fill) {
  body_ << "<text x=\"" << num(x) << "\" y=\"" << num(y) << "\" font-family=\"sans-serif\" font-size=\""
        << num(size_px) << "\" text-anchor=\"" << anchor << "\" fill=\"" << fill << "\">" << xml_escape(s)
        << "</text>\n";
}

std::string Svg::str() const {
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width_px_) << "\" height=\""
    << num(height_px_) << "\" viewBox=\"0 0 " << num(width_px_) << " " << num(height_px_) << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << body_.str() << "</svg>\n";
  return o.str();
}

bool Svg::save(const std::string& path, std::string* error) const {
  std::ofstream f(path, std::ios::binary);
  if (f) f << str();
  if (f) f.close();  // a full disk shows here, not before
  if (!f) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

}  // namespace hybridloc::carmen
