// cib_plot: see plot.h for the contract. The layout (margins in character heights, panel cells on
// the page) is ours; everything drawn inside a panel (ticks, numbers, legend, colour bar, text) is
// PLplot's.
#include "plot.h"

#include <plplot.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

namespace cib::plot {

namespace {

// A qualitative palette (Tableau 10 order), readable on white and in grey print.
const Rgb kPalette[] = {{31, 119, 180}, {214, 39, 40},  {44, 160, 44},  {255, 127, 14}, {148, 103, 189},
                        {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
constexpr int kPaletteSize = sizeof kPalette / sizeof kPalette[0];
// cmap0: 0 background, 1 black, 2 grid grey, 3.. the series of the panel being drawn (one each).
constexpr int kBlack = 1, kGrid = 2, kFirstSeries = 3, kMaxSeries = 40;

std::mutex& PlplotLock() {
  static std::mutex mu;
  return mu;
}

Series& AddSeries(Axes* a, Series::Kind kind, std::string name) {
  a->series.emplace_back();
  Series& s = a->series.back();
  s.kind = kind;
  s.name = std::move(name);
  return s;
}

// ---- checks (contract 5) -------------------------------------------------------------------

std::string Where(const Figure& f, size_t panel, const Series* s) {
  std::ostringstream o;
  o << "plot \"" << f.title << "\", panel " << panel + 1;
  if (!f.panels[panel].title.empty()) o << " (\"" << f.panels[panel].title << "\")";
  if (s) o << ", series \"" << s->name << "\"";
  return o.str();
}

void CheckLength(const Figure& f, size_t p, const Series& s, const char* field, size_t n, size_t want) {
  if (n != want)
    throw PlotError(Where(f, p, &s) + ": " + field + " has " + std::to_string(n) + " values, x has " +
                    std::to_string(want));
}

void CheckFinite(const Figure& f, size_t p, const Series& s, const char* field, const std::vector<double>& v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw PlotError(Where(f, p, &s) + ": " + field + "[" + std::to_string(i) + "] is not a finite number");
}

void CheckSeries(const Figure& f, size_t p, const Series& s) {
  const size_t n = s.x.size();
  using K = Series::Kind;
  if (s.kind != K::kBand) CheckLength(f, p, s, "y", s.y.size(), n);
  if (s.kind == K::kBand || s.kind == K::kErrorBars) {
    CheckLength(f, p, s, "lo", s.lo.size(), n);
    CheckLength(f, p, s, "hi", s.hi.size(), n);
  }
  if (s.kind == K::kVectors) {
    CheckLength(f, p, s, "dx", s.dx.size(), n);
    CheckLength(f, p, s, "dy", s.dy.size(), n);
  }
  if (s.kind == K::kColoured) CheckLength(f, p, s, "value", s.value.size(), n);
  for (const auto& [name, v] : {std::pair<const char*, const std::vector<double>*>{"x", &s.x}, {"y", &s.y},
                                {"lo", &s.lo}, {"hi", &s.hi}, {"dx", &s.dx}, {"dy", &s.dy}, {"value", &s.value}})
    CheckFinite(f, p, s, name, *v);
  if (!(s.width > 0) || !(s.mark_scale > 0)) throw PlotError(Where(f, p, &s) + ": width and mark_scale must be > 0");
}

void CheckFigure(const Figure& f, unsigned formats) {
  if (formats == 0 || (formats & ~(kPng | kSvg | kPdf)) != 0) throw PlotError("plot \"" + f.title + "\": no known format asked for");
  if (f.width_px < 100 || f.height_px < 100 || f.width_px > 10000 || f.height_px > 10000)
    throw PlotError("plot \"" + f.title + "\": size " + std::to_string(f.width_px) + " x " + std::to_string(f.height_px) +
                    " px outside [100, 10000]");
  if (f.panels.empty()) throw PlotError("plot \"" + f.title + "\": no panel");
  if (f.columns < 1) throw PlotError("plot \"" + f.title + "\": columns must be >= 1");
  size_t points = 0;
  for (size_t p = 0; p < f.panels.size(); ++p) {
    const Axes& a = f.panels[p];
    if (a.series.size() > static_cast<size_t>(kMaxSeries))
      throw PlotError(Where(f, p, nullptr) + ": more than " + std::to_string(kMaxSeries) + " series");
    for (const Range* r : {a.x_range ? &*a.x_range : nullptr, a.y_range ? &*a.y_range : nullptr})
      if (r && !(std::isfinite(r->min) && std::isfinite(r->max) && r->max > r->min))
        throw PlotError(Where(f, p, nullptr) + ": a range must have finite min < max");
    for (const Series& s : a.series) {
      CheckSeries(f, p, s);
      points += s.x.size();
    }
  }
  if (points == 0) throw PlotError("plot \"" + f.title + "\": no data in any panel");
}

// The devices this PLplot has (its drivers are separate Debian packages).
void CheckDevice(const char* device, const char* package) {
  const char* menu[128];
  const char* names[128];
  const char** m = menu;
  const char** d = names;
  int n = 128;
  plgDevs(&m, &d, &n);
  for (int i = 0; i < n; ++i)
    if (std::string(names[i]) == device) return;
  throw PlotError(std::string("PLplot has no '") + device + "' device: install the Debian package " + package);
}

// ---- ranges (contract 1) -------------------------------------------------------------------

struct Extent {
  double min = INFINITY, max = -INFINITY;
  void Add(double v) {
    if (!std::isfinite(v)) return;
    min = std::min(min, v);
    max = std::max(max, v);
  }
};

// A coordinate as drawn: log10 on a log axis, NaN when it cannot be drawn there.
double Map(double v, bool log) { return !log ? v : v > 0 ? std::log10(v) : NAN; }

Range Padded(const Extent& e, std::optional<Range> fixed, bool log) {
  if (fixed) return log ? Range{Map(fixed->min, true), Map(fixed->max, true)} : *fixed;
  if (!(e.max >= e.min)) return {0, 1};
  double lo = e.min, hi = e.max;
  if (hi - lo < 1e-12 * std::max(1.0, std::fabs(hi))) {
    const double d = std::max(std::fabs(hi) * 0.05, 1e-9);
    lo -= d, hi += d;
  }
  const double m = 0.04 * (hi - lo);
  return {lo - m, hi + m};
}

void DataExtent(const Axes& a, Extent* ex, Extent* ey) {
  for (const Series& s : a.series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      const double x = Map(s.x[i], a.log_x);
      if (s.kind == Series::Kind::kBand || s.kind == Series::Kind::kErrorBars) {
        ex->Add(x);
        ey->Add(Map(s.lo[i], a.log_y));
        ey->Add(Map(s.hi[i], a.log_y));
        continue;
      }
      ex->Add(x);
      ey->Add(Map(s.y[i], a.log_y));
      if (s.kind == Series::Kind::kVectors) {
        ex->Add(Map(s.x[i] + s.dx[i], a.log_x));
        ey->Add(Map(s.y[i] + s.dy[i], a.log_y));
      }
    }
}

// ---- drawing ---------------------------------------------------------------------------------

void SetColour(int index, Rgb c, double alpha = 1.0) { plscol0a(index, c.r, c.g, c.b, alpha); }

// Width of text (mm) at character height ch_mm, from its number of characters: PLplot keeps its
// own measure (plstrl) private, and the average advance of DejaVu Sans, Pango's default here, is
// below kAdvance of the character height PLplot sets (measured on PNG renders of long titles).
constexpr double kAdvance = 0.72;
double EstimatedWidthMm(const std::string& text, double ch_mm) {
  size_t chars = 0;
  for (unsigned char c : text) chars += (c & 0xC0) != 0x80;  // UTF-8 code points
  return static_cast<double>(chars) * ch_mm * kAdvance;
}

// Text of `text` at (side, disp, pos, just) of plmtex, drawn smaller if it is longer than avail_mm.
void FittedText(const char* side, double disp, double pos, double just, const std::string& text, double avail_mm,
                double scale) {
  if (text.empty()) return;
  plschr(0, scale);
  PLFLT def = 0, ht = 0;
  plgchr(&def, &ht);
  const double len = EstimatedWidthMm(text, ht);
  if (len > avail_mm && len > 0) plschr(0, scale * avail_mm / len);
  plmtex(side, disp, pos, just, text.c_str());
  plschr(0, scale);
}

// Mapped copies of the points of s that can be drawn on these axes (both coordinates finite).
struct Mapped {
  std::vector<double> x, y, a, b;  // a, b: lo/hi, or the vector's tip, as drawn
  std::vector<double> value;
};

Mapped MapSeries(const Axes& ax, const Series& s) {
  Mapped m;
  using K = Series::Kind;
  for (size_t i = 0; i < s.x.size(); ++i) {
    const double x = Map(s.x[i], ax.log_x);
    double y = 0, a = 0, b = 0;
    if (s.kind == K::kBand || s.kind == K::kErrorBars) {
      a = Map(s.lo[i], ax.log_y);
      b = Map(s.hi[i], ax.log_y);
      y = s.kind == K::kBand ? a : Map(s.y[i], ax.log_y);
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
    } else if (s.kind == K::kVectors) {
      y = Map(s.y[i], ax.log_y);
      a = Map(s.x[i] + s.dx[i], ax.log_x);
      b = Map(s.y[i] + s.dy[i], ax.log_y);
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
    } else {
      y = Map(s.y[i], ax.log_y);
    }
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    m.x.push_back(x);
    m.y.push_back(y);
    m.a.push_back(a);
    m.b.push_back(b);
    if (s.kind == K::kColoured) m.value.push_back(s.value[i]);
  }
  return m;
}

// A blue-to-red map through a light yellow, legible for the common colour-vision deficiencies.
void ColourMap1() {
  const PLFLT pos[3] = {0.0, 0.5, 1.0}, r[3] = {0.19, 0.98, 0.84}, g[3] = {0.21, 0.85, 0.15}, b[3] = {0.58, 0.35, 0.11};
  plscmap1n(256);
  plscmap1l(1, 3, pos, r, g, b, nullptr);
}

void DrawSeries(const Axes& ax, const Series& s, int index, const Extent& values) {
  const Mapped m = MapSeries(ax, s);
  const int n = static_cast<int>(m.x.size());
  if (n == 0) return;
  plwidth(s.width);
  plssym(0, s.mark_scale);
  using K = Series::Kind;
  plcol0(index);
  switch (s.kind) {
    case K::kLine:
      plline(n, m.x.data(), m.y.data());
      if (s.marks) plpoin(n, m.x.data(), m.y.data(), 17);
      break;
    case K::kPoints:
      plpoin(n, m.x.data(), m.y.data(), 17);
      break;
    case K::kBand: {
      std::vector<double> px(m.x), py(m.b);
      for (int i = n - 1; i >= 0; --i) px.push_back(m.x[i]), py.push_back(m.a[i]);
      plfill(static_cast<int>(px.size()), px.data(), py.data());
      break;
    }
    case K::kErrorBars:
      plerry(n, m.x.data(), m.a.data(), m.b.data());
      plpoin(n, m.x.data(), m.y.data(), 17);
      break;
    case K::kVectors:
      for (int i = 0; i < n; ++i) pljoin(m.x[i], m.y[i], m.a[i], m.b[i]);
      plssym(0, s.mark_scale * 0.5);
      plpoin(n, m.x.data(), m.y.data(), 17);
      break;
    case K::kColoured: {
      const double span = values.max > values.min ? values.max - values.min : 1.0;
      for (int i = 0; i < n; ++i) {
        plcol1((m.value[i] - values.min) / span);
        plpoin(1, &m.x[i], &m.y[i], 17);
      }
      break;
    }
  }
  plwidth(1.0);
}

// The corner of the panel (PLplot position bits) with the fewest data points in a box of 40 % x 35 %
// of the frame: where the legend hides the least. Ties go to top right, top left, bottom right.
int EmptiestCorner(const Axes& ax, const Range& xr, const Range& yr) {
  const int corners[4] = {PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
                          PL_POSITION_BOTTOM | PL_POSITION_RIGHT, PL_POSITION_BOTTOM | PL_POSITION_LEFT};
  int count[4] = {0, 0, 0, 0};
  for (const Series& s : ax.series) {
    const Mapped m = MapSeries(ax, s);
    for (size_t i = 0; i < m.x.size(); ++i) {
      const double u = (m.x[i] - xr.min) / (xr.max - xr.min);
      double v = (m.y[i] - yr.min) / (yr.max - yr.min);
      if (ax.y_down) v = 1 - v;
      const bool right = u > 0.6, left = u < 0.4, top = v > 0.65, bottom = v < 0.35;
      if (top && right) ++count[0];
      if (top && left) ++count[1];
      if (bottom && right) ++count[2];
      if (bottom && left) ++count[3];
    }
  }
  int best = 0;
  for (int k = 1; k < 4; ++k)
    if (count[k] < count[best]) best = k;
  return corners[best];
}

// The legend of the named series (two or more) and the notes (text lines without a symbol), in
// one box in the emptiest corner.
void DrawLegend(const Axes& ax, double scale, const Range& xr, const Range& yr) {
  std::vector<const Series*> named;
  std::vector<int> idx;
  for (size_t i = 0; i < ax.series.size(); ++i)
    if (!ax.series[i].name.empty()) named.push_back(&ax.series[i]), idx.push_back(kFirstSeries + static_cast<int>(i));
  if (!ax.legend || named.size() < 2) named.clear();
  if (named.empty() && ax.notes.empty()) return;
  const int n = static_cast<int>(named.size() + ax.notes.size());
  std::vector<PLINT> opt(n, PL_LEGEND_NONE), text_col(n, kBlack), box_col(n, kBlack), box_pat(n, 0),
      line_col(n, kBlack), line_sty(n, 1), sym_col(n, kBlack), sym_num(n, 1);
  std::vector<PLFLT> box_scale(n, 0.8), box_lw(n, 1), line_w(n, 1), sym_scale(n, 1.0);
  std::vector<const char*> text(n), sym(n, "•");
  for (size_t i = 0; i < named.size(); ++i) {
    const Series& s = *named[i];
    using K = Series::Kind;
    opt[i] = s.kind == K::kBand ? PL_LEGEND_COLOR_BOX
             : (s.kind == K::kLine || s.kind == K::kVectors) ? PL_LEGEND_LINE
                                                              : PL_LEGEND_SYMBOL;
    text[i] = s.name.c_str();
    box_col[i] = line_col[i] = sym_col[i] = idx[i];
    line_w[i] = s.width;
  }
  for (size_t k = 0; k < ax.notes.size(); ++k) text[named.size() + k] = ax.notes[k].c_str();
  PLFLT w = 0, h = 0;
  plschr(0, scale * 0.85);
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, EmptiestCorner(ax, xr, yr) | PL_POSITION_INSIDE,
           0.01, 0.01, named.empty() ? 0.0 : 0.06, 0, kBlack, 1, 0, 0, n, opt.data(), 1.0, 1.0, 1.8, 0.0,
           text_col.data(), text.data(), box_col.data(), box_pat.data(), box_scale.data(), box_lw.data(),
           line_col.data(), line_sty.data(), line_w.data(), sym_col.data(), sym_scale.data(), sym_num.data(),
           sym.data());
  plschr(0, scale);
}

void DrawColourBar(const Axes& ax, const Extent& values, double scale) {
  PLFLT w = 0, h = 0;
  PLINT label_opts[1] = {PL_COLORBAR_LABEL_RIGHT};
  const char* labels[1] = {ax.colour_label.c_str()};
  const char* axis_opts[1] = {"bcvtm"};
  PLFLT ticks[1] = {0};
  PLINT sub_ticks[1] = {0};
  PLINT n_values[1] = {2};
  const double hi = values.max > values.min ? values.max : values.min + 1;
  PLFLT v[2] = {values.min, hi};
  const PLFLT* vals[1] = {v};
  plschr(0, scale * 0.85);
  plcolorbar(&w, &h, PL_COLORBAR_GRADIENT, PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.025, 0.0,
             0.035, 0.9, 0, kBlack, 1, 0, 0, 0, 0, 1, label_opts, labels, 1, axis_opts, ticks, sub_ticks, n_values, vals);
  plschr(0, scale);
}

struct Page {
  double w_mm = 0, h_mm = 0, ch_mm = 0;  // page size, character height at scale 1
};

// Viewport (normalised page coordinates) of the panel in cell [x0, x1] x [y0, y1]; margins in
// character heights: room for tick numbers, labels, the title and a colour bar.
void PanelViewport(const Page& pg, const Axes& a, bool colour_bar, double scale, double x0, double x1, double y0,
                   double y1, const Range& xr, const Range& yr) {
  const double ch = pg.ch_mm * scale;
  const double left = (a.tick_labels ? 6.5 : 0.8) + (a.y_label.empty() ? 0.5 : 2.2);
  const double bottom = (a.tick_labels ? 2.0 : 0.6) + (a.x_label.empty() ? 0.5 : 2.0);
  const double top = a.title.empty() ? 0.8 : 2.3;
  const double right = colour_bar ? 11.0 : 1.5;
  double vx0 = x0 + left * ch / pg.w_mm, vx1 = x1 - right * ch / pg.w_mm;
  double vy0 = y0 + bottom * ch / pg.h_mm, vy1 = y1 - top * ch / pg.h_mm;
  if (vx1 - vx0 < 0.02) vx1 = vx0 + 0.02;
  if (vy1 - vy0 < 0.02) vy1 = vy0 + 0.02;
  if (a.equal_aspect) {
    const double w = (vx1 - vx0) * pg.w_mm, h = (vy1 - vy0) * pg.h_mm;
    const double want = (yr.max - yr.min) / (xr.max - xr.min);  // height / width
    if (h / w > want) {
      const double nh = w * want / pg.h_mm, c = 0.5 * (vy0 + vy1);
      vy0 = c - nh / 2, vy1 = c + nh / 2;
    } else {
      const double nw = h / want / pg.w_mm, c = 0.5 * (vx0 + vx1);
      vx0 = c - nw / 2, vx1 = c + nw / 2;
    }
  }
  plvpor(vx0, vx1, vy0, vy1);
}

void DrawPanel(const Page& pg, const Axes& a, double scale, double x0, double x1, double y0, double y1) {
  Extent ex, ey, values;
  DataExtent(a, &ex, &ey);
  bool colour_bar = false;
  for (const Series& s : a.series)
    if (s.kind == Series::Kind::kColoured) {
      colour_bar = true;
      for (double v : s.value) values.Add(v);
    }
  const Range xr = Padded(ex, a.x_range, a.log_x), yr = Padded(ey, a.y_range, a.log_y);
  PanelViewport(pg, a, colour_bar, scale, x0, x1, y0, y1, xr, yr);
  if (a.y_down)
    plwind(xr.min, xr.max, yr.max, yr.min);
  else
    plwind(xr.min, xr.max, yr.min, yr.max);
  const std::string lx = a.log_x ? "l" : "", ly = a.log_y ? "l" : "";
  plschr(0, scale);
  if (a.grid) {
    plcol0(kGrid);
    plbox(("g" + lx).c_str(), 0, 0, ("g" + ly).c_str(), 0, 0);
  }
  if (colour_bar) ColourMap1();
  for (size_t i = 0; i < a.series.size(); ++i) {
    const Series& s = a.series[i];
    const int index = kFirstSeries + static_cast<int>(i);
    const Rgb c = s.colour ? *s.colour : kPalette[i % kPaletteSize];
    SetColour(index, c, s.kind == Series::Kind::kBand ? 0.25 : 1.0);
    DrawSeries(a, s, index, values);
  }
  plcol0(kBlack);
  plbox(((a.tick_labels ? "bcnst" : "bc") + lx).c_str(), 0, 0, ((a.tick_labels ? "bcnstv" : "bc") + ly).c_str(), 0, 0);
  PLFLT vxmin, vxmax, vymin, vymax;
  plgvpd(&vxmin, &vxmax, &vymin, &vymax);
  const double width_mm = (x1 - x0) * pg.w_mm * 0.98, vp_h_mm = (vymax - vymin) * pg.h_mm;
  FittedText("t", 0.8, 0.5, 0.5, a.title, width_mm, scale);
  FittedText("b", a.tick_labels ? 3.2 : 1.2, 0.5, 0.5, a.x_label, (vxmax - vxmin) * pg.w_mm, scale);
  FittedText("l", a.tick_labels ? 7.2 : 1.2, 0.5, 0.5, a.y_label, vp_h_mm, scale);
  DrawLegend(a, scale, xr, yr);
  if (colour_bar) DrawColourBar(a, values, scale);
}

void Render(const Figure& f, const char* device, const std::string& path) {
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev(device);
  plsfnam(path.c_str());
  plspage(0, 0, f.width_px, f.height_px, 0, 0);
  plscmap0n(kFirstSeries + kMaxSeries);
  plscolbg(255, 255, 255);
  plscol0(kBlack, 0, 0, 0);
  plscol0a(kGrid, 200, 200, 200, 1.0);
  plinit();
  pladv(0);
  Page pg;
  PLFLT xmin, xmax, ymin, ymax, def, ht;
  plgspa(&xmin, &xmax, &ymin, &ymax);
  plgchr(&def, &ht);
  pg.w_mm = xmax - xmin, pg.h_mm = ymax - ymin, pg.ch_mm = def;
  const int n = static_cast<int>(f.panels.size()), cols = std::min(f.columns, n), rows = (n + cols - 1) / cols;
  const double scale = rows > 1 ? std::max(0.5, 1.0 / std::sqrt(static_cast<double>(rows))) : 1.0;
  const double top = f.title.empty() ? 0.0 : 2.4 * pg.ch_mm / pg.h_mm;
  if (!f.title.empty()) {
    plvpor(0, 1, 0, 1);
    plwind(0, 1, 0, 1);
    plcol0(kBlack);
    FittedText("t", -1.5, 0.5, 0.5, f.title, pg.w_mm * 0.96, 1.05);
  }
  for (int i = 0; i < n; ++i) {
    const int r = i / cols, c = i % cols;
    const double cell_h = (1.0 - top) / rows;
    const double y1 = 1.0 - top - r * cell_h;
    DrawPanel(pg, f.panels[i], scale, static_cast<double>(c) / cols, static_cast<double>(c + 1) / cols, y1 - cell_h, y1);
  }
  plend1();
}

}  // namespace

Series& Axes::Line(std::string name, std::vector<double> x, std::vector<double> y) {
  Series& s = AddSeries(this, Series::Kind::kLine, std::move(name));
  s.x = std::move(x), s.y = std::move(y);
  return s;
}

Series& Axes::Points(std::string name, std::vector<double> x, std::vector<double> y) {
  Series& s = AddSeries(this, Series::Kind::kPoints, std::move(name));
  s.x = std::move(x), s.y = std::move(y);
  return s;
}

Series& Axes::Band(std::string name, std::vector<double> x, std::vector<double> lo, std::vector<double> hi) {
  Series& s = AddSeries(this, Series::Kind::kBand, std::move(name));
  s.x = std::move(x), s.lo = std::move(lo), s.hi = std::move(hi);
  return s;
}

Series& Axes::ErrorBars(std::string name, std::vector<double> x, std::vector<double> y, const std::vector<double>& sigma) {
  Series& s = AddSeries(this, Series::Kind::kErrorBars, std::move(name));
  s.x = std::move(x), s.y = std::move(y);
  // One bar per sigma: a sigma missing or too many is a length that Write() names (lo, hi).
  for (size_t i = 0; i < sigma.size(); ++i) {
    const double y = i < s.y.size() ? s.y[i] : 0.0;
    s.lo.push_back(y - sigma[i]), s.hi.push_back(y + sigma[i]);
  }
  return s;
}

Series& Axes::Vectors(std::string name, std::vector<double> x, std::vector<double> y, std::vector<double> dx,
                      std::vector<double> dy) {
  Series& s = AddSeries(this, Series::Kind::kVectors, std::move(name));
  s.x = std::move(x), s.y = std::move(y), s.dx = std::move(dx), s.dy = std::move(dy);
  return s;
}

Series& Axes::Coloured(std::string name, std::vector<double> x, std::vector<double> y, std::vector<double> value,
                       std::string colour_label) {
  Series& s = AddSeries(this, Series::Kind::kColoured, std::move(name));
  s.x = std::move(x), s.y = std::move(y), s.value = std::move(value);
  this->colour_label = std::move(colour_label);
  return s;
}

Rgb PaletteColour(int i) { return kPalette[((i % kPaletteSize) + kPaletteSize) % kPaletteSize]; }

Axes& Figure::Add(std::string title, std::string x_label, std::string y_label) {
  panels.emplace_back();
  Axes& a = panels.back();
  a.title = std::move(title), a.x_label = std::move(x_label), a.y_label = std::move(y_label);
  return a;
}

unsigned ParseFormats(const std::string& list) {
  unsigned f = 0;
  std::stringstream ss(list);
  std::string w;
  while (std::getline(ss, w, ',')) {
    if (w == "png") f |= kPng;
    else if (w == "svg") f |= kSvg;
    else if (w == "pdf") f |= kPdf;
    else throw PlotError("plot format '" + w + "' is not one of png, svg, pdf");
  }
  if (!f) throw PlotError("no plot format given (png, svg, pdf)");
  return f;
}

std::vector<std::string> Write(const Figure& figure, const std::string& base_path, unsigned formats) {
  CheckFigure(figure, formats);
  struct Out {
    unsigned format;
    const char* device;
    const char* package;
    const char* ext;
  };
  static const Out kOuts[] = {{kPng, "pngcairo", "plplot-driver-cairo", ".png"},
                              {kSvg, "svg", "libplplot17", ".svg"},
                              {kPdf, "pdfcairo", "plplot-driver-cairo", ".pdf"}};
  std::lock_guard<std::mutex> lock(PlplotLock());
  for (const Out& o : kOuts)
    if (formats & o.format) CheckDevice(o.device, o.package);
  std::vector<std::string> written;
  for (const Out& o : kOuts) {
    if (!(formats & o.format)) continue;
    Render(figure, o.device, base_path + o.ext);
    written.push_back(base_path + o.ext);
  }
  return written;
}

}  // namespace cib::plot
