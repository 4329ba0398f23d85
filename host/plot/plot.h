// cib_plot: the figures of CIB Station's reports, drawn by PLplot (axes, ticks, tick labels, legends,
// colour bars, Unicode text through Pango) and written as PNG (PLplot's pngcairo device), SVG (its
// svg device: text stays text) and PDF (pdfcairo). It knows nothing of the station: the adjustment,
// the calibration, the session, benchmarks and tools link it alone (PLplot only, no OpenCV).
//
// A figure is data, not drawing calls:
//
//   plot::Figure f("point σ against distance from the centre");
//   plot::Axes& a = f.Add("block I", "distance from the centre (m)", "σ (mm)");
//   a.Points("points", d, s);                          // markers
//   a.Line("2nd-order fit", x, fit);                   // a polyline
//   a.Band("fit ± 1σ", x, lo, hi);                     // filled band between lo(x) and hi(x)
//   a.ErrorBars("θ ± 1σ", x, y, sigma);                // markers with vertical bars y ± sigma
//   a.Vectors("residuals", x, y, dx, dy);              // segments (x, y) -> (x + dx, y + dy), dot at (x, y)
//   a.Coloured("points", x, y, value, "σ (mm)");        // markers coloured by value, with a colour bar
//   a.notes.push_back("σ = 0.1 + 0.2 d (mm)");         // text lines under the legend
//   plot::Write(f, dir + "/point_sigma");              // point_sigma.png and point_sigma.svg
//
// Contract:
//  1. Axis ranges come from the data of every series (bands, bars and vector tips included) with a
//     4 % margin, unless Axes::x_range / y_range are set. Log axes (log_x, log_y) leave out the
//     points whose coordinate is <= 0; equal_aspect makes one unit as long on both axes (plans);
//     y_down puts y = min at the top (image coordinates).
//  2. The panels of a figure are laid out in Figure::columns columns, row after row, under the
//     figure's title; each panel has its own title and labels. Text shrinks with the number of rows.
//  3. A title or label that does not fit its width is drawn smaller until it fits: never cut.
//  4. Series take their colours from one palette, in order, unless they set `colour`. A legend is
//     drawn when a panel has two or more named series (legend = false hides it); the notes follow
//     it in the same box, which goes to the corner of the frame with the fewest data points.
//  5. Write() checks everything first — equal lengths, finite numbers, at least one point in the
//     figure, a known format, PLplot's devices installed — and throws PlotError naming the panel,
//     the series and what is wrong; then nothing is written. It returns the paths it wrote
//     (base + ".png", ".svg", ".pdf" in that order). PLplot is not thread-safe: Write() holds one
//     process-wide lock, so any thread may call it.
#ifndef CIB_PLOT_PLOT_H
#define CIB_PLOT_PLOT_H

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cib::plot {

class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

struct Series {
  enum class Kind { kLine, kPoints, kBand, kErrorBars, kVectors, kColoured };
  Kind kind = Kind::kLine;
  std::string name;            // legend text ("" = not in the legend)
  std::optional<Rgb> colour;   // default: the palette's next colour
  std::vector<double> x, y;    // every kind; kBand: x only
  std::vector<double> lo, hi;  // kBand: lower and upper edge at x; kErrorBars: y - sigma, y + sigma
  std::vector<double> dx, dy;  // kVectors: the segment from (x, y) (data units)
  std::vector<double> value;   // kColoured: mapped to colour over [min, max] of value
  double width = 1.5;          // line width (PLplot units, about 1/3 px at 800 px wide)
  double mark_scale = 0.6;     // marker size relative to the default
  bool marks = false;          // kLine: a marker at every point too
};

struct Range {
  double min = 0, max = 1;
};

struct Axes {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  bool equal_aspect = false;  // one unit as long on x as on y
  bool y_down = false;        // y grows downwards (image rows)
  bool grid = true;           // light grid at the major ticks
  bool tick_labels = true;    // numbers at the ticks (false: small multiples)
  bool legend = true;
  std::optional<Range> x_range, y_range;
  std::string colour_label;   // label of the colour bar of kColoured series
  std::vector<std::string> notes;
  std::vector<Series> series;

  Series& Line(std::string name, std::vector<double> x, std::vector<double> y);
  Series& Points(std::string name, std::vector<double> x, std::vector<double> y);
  Series& Band(std::string name, std::vector<double> x, std::vector<double> lo, std::vector<double> hi);
  Series& ErrorBars(std::string name, std::vector<double> x, std::vector<double> y, const std::vector<double>& sigma);
  Series& Vectors(std::string name, std::vector<double> x, std::vector<double> y, std::vector<double> dx,
                  std::vector<double> dy);
  Series& Coloured(std::string name, std::vector<double> x, std::vector<double> y, std::vector<double> value,
                   std::string colour_label);
};

struct Figure {
  explicit Figure(std::string title = "", int width_px = 900, int height_px = 560)
      : title(std::move(title)), width_px(width_px), height_px(height_px) {}
  std::string title;
  int width_px, height_px;  // PNG size; SVG and PDF get the same size in points
  int columns = 1;
  std::vector<Axes> panels;

  Axes& Add(std::string title, std::string x_label, std::string y_label);
};

// Colour i of the palette the series take in order (to give two series one colour).
Rgb PaletteColour(int i);

enum Format : unsigned { kPng = 1, kSvg = 2, kPdf = 4 };

// Parses "png", "svg", "pdf", comma separated ("png,svg"); throws PlotError naming a bad word.
unsigned ParseFormats(const std::string& list);

// Writes the figure as base_path + ".png" / ".svg" / ".pdf" (folders must exist). See the contract.
std::vector<std::string> Write(const Figure& figure, const std::string& base_path, unsigned formats = kPng | kSvg);

}  // namespace cib::plot

#endif
