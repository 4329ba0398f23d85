// cib_plot against the files PLplot writes: the PNG's size from its header, the SVG's text (PLplot's
// svg device keeps text as text, written as &#x..; entities) and colours, the PDF's signature; the
// checks that refuse a figure before anything is written; two threads writing at once.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "plot/plot.h"

namespace fs = std::filesystem;
using namespace cib::plot;

namespace {

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cib-plot-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Base(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Width and height from a PNG's IHDR chunk (big-endian at bytes 16 and 20).
std::pair<int, int> PngSize(const std::string& path) {
  const std::string b = Slurp(path);
  if (b.size() < 24 || b.compare(1, 3, "PNG") != 0) return {-1, -1};
  auto be = [&](size_t i) {
    return (static_cast<unsigned char>(b[i]) << 24) | (static_cast<unsigned char>(b[i + 1]) << 16) |
           (static_cast<unsigned char>(b[i + 2]) << 8) | static_cast<unsigned char>(b[i + 3]);
  };
  return {static_cast<int>(be(16)), static_cast<int>(be(20))};
}

struct SvgText {
  std::string text;
  double font_size;
};

void AppendUtf8(std::string* out, unsigned cp) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

// Every <text> of the SVG: its font-size and its tspans' text with the entities decoded.
std::vector<SvgText> SvgTexts(const std::string& svg) {
  std::vector<SvgText> out;
  size_t at = 0;
  while ((at = svg.find("<text", at)) != std::string::npos) {
    const size_t end = svg.find("</text>", at);
    const std::string el = svg.substr(at, end - at);
    at = end;
    SvgText t{"", 0};
    const size_t fs = el.find("font-size=\"");
    if (fs != std::string::npos) t.font_size = std::atof(el.c_str() + fs + 11);
    for (size_t i = el.find('>'); i != std::string::npos && i < el.size(); ++i) {
      if (el.compare(i, 3, "&#x") == 0) {
        const size_t semi = el.find(';', i);
        AppendUtf8(&t.text, static_cast<unsigned>(std::stoul(el.substr(i + 3, semi - i - 3), nullptr, 16)));
        i = semi;
      }
    }
    out.push_back(t);
  }
  return out;
}

const SvgText* FindText(const std::vector<SvgText>& texts, const std::string& s) {
  for (const SvgText& t : texts)
    if (t.text == s) return &t;
  return nullptr;
}

Figure Simple(const std::string& title) {
  Figure f(title, 640, 400);
  Axes& a = f.Add("panel", "distance (m)", "σ (mm)");
  std::vector<double> x, y, lo, hi;
  for (int i = 0; i <= 10; ++i) {
    x.push_back(i);
    y.push_back(0.5 * i);
    lo.push_back(0.5 * i - 0.2);
    hi.push_back(0.5 * i + 0.2);
  }
  a.Band("± 1σ", x, lo, hi);
  a.Line("fit", x, y).colour = Rgb{0x12, 0x34, 0x56};
  a.Points("points", x, y);
  return f;
}

}  // namespace

TEST_F(PlotTest, WritesPngSvgAndPdfOfTheAskedSize) {
  const std::vector<std::string> files = Write(Simple("three formats"), Base("f"), kPng | kSvg | kPdf);
  ASSERT_EQ(files, (std::vector<std::string>{Base("f") + ".png", Base("f") + ".svg", Base("f") + ".pdf"}));
  EXPECT_EQ(PngSize(files[0]), std::make_pair(640, 400));
  const std::string svg = Slurp(files[1]);
  EXPECT_NE(svg.find("viewBox=\"0 0 640 400\""), std::string::npos);
  EXPECT_EQ(Slurp(files[2]).compare(0, 5, "%PDF-"), 0);
}

TEST_F(PlotTest, SvgHoldsTheTextLabelsTicksAndColours) {
  const auto files = Write(Simple("point σ against distance"), Base("t"), kSvg);
  ASSERT_EQ(files.size(), 1u);
  const std::string svg = Slurp(files[0]);
  const auto texts = SvgTexts(svg);
  for (const char* s : {"point σ against distance", "panel", "distance (m)", "σ (mm)", "± 1σ", "fit", "points"})
    EXPECT_NE(FindText(texts, s), nullptr) << "no text '" << s << "' in the SVG";
  // The x axis spans the data (0 .. 10, 4 % margin): PLplot's ticks label 0 and 10, nothing past them.
  EXPECT_NE(FindText(texts, "0"), nullptr);
  EXPECT_NE(FindText(texts, "10"), nullptr);
  EXPECT_EQ(FindText(texts, "12"), nullptr);
  EXPECT_NE(svg.find("#123456"), std::string::npos) << "the line's own colour";
  EXPECT_NE(svg.find("#1F77B4"), std::string::npos) << "the band takes the palette's first colour";
}

TEST_F(PlotTest, TooLongATitleIsDrawnSmallerNotCut) {
  std::string long_title;
  while (long_title.size() < 140) long_title += "residual vectors per image, magnified; ";
  long_title.resize(140);
  Write(Simple("short"), Base("short"), kSvg);
  Write(Simple(long_title), Base("long"), kSvg);
  const auto s = SvgTexts(Slurp(Base("short") + ".svg")), l = SvgTexts(Slurp(Base("long") + ".svg"));
  const SvgText* ts = FindText(s, "short");
  const SvgText* tl = FindText(l, long_title);
  ASSERT_TRUE(ts && tl);
  EXPECT_EQ(tl->text.size(), 140u) << "the whole title is there";
  // DejaVu Sans (the sans-serif here) advances about 0.55 em per character of such text: at its
  // font size the title must fit the 640 pt of the figure.
  EXPECT_LT(tl->font_size, 0.7 * ts->font_size);
  EXPECT_LT(tl->font_size * 0.55 * 140, 640.0);
}

TEST_F(PlotTest, LogAxesLeaveOutWhatTheyCannotDraw) {
  Figure f("log", 600, 400);
  Axes& a = f.Add("", "n", "s");
  a.log_x = a.log_y = true;
  a.Line("time", {0, 10, 100, 1000}, {1, 0.01, 0.1, 1}).marks = true;  // x = 0 has no log
  const auto texts = SvgTexts(Slurp(Write(f, Base("log"), kSvg)[0]));
  // Ticks of a log axis are powers of ten, "10" with the exponent raised: 10¹ .. 10³ on x (x = 0
  // left out: it has no logarithm), 10⁻² .. 10⁰ on y, nothing beyond.
  EXPECT_NE(FindText(texts, "101"), nullptr);
  EXPECT_NE(FindText(texts, "103"), nullptr);
  EXPECT_NE(FindText(texts, "10-2"), nullptr);
  EXPECT_EQ(FindText(texts, "10-3"), nullptr);
  EXPECT_EQ(FindText(texts, "104"), nullptr);
}

TEST_F(PlotTest, RefusesBadFiguresNamingWhatIsWrongAndWritesNothing) {
  auto refused = [&](const Figure& f, unsigned formats, const std::string& want) {
    try {
      Write(f, Base("bad"), formats);
      ADD_FAILURE() << "not refused: " << want;
    } catch (const PlotError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(Base("bad") + ".png"));
    EXPECT_FALSE(fs::exists(Base("bad") + ".svg"));
  };
  Figure lengths("lengths");
  lengths.Add("p", "", "").Line("s", {1, 2, 3}, {1, 2});
  refused(lengths, kPng, "panel 1 (\"p\"), series \"s\": y has 2 values, x has 3");
  Figure nan("nan");
  nan.Add("", "", "").Points("pts", {1, 2}, {1, std::nan("")});
  refused(nan, kPng, "series \"pts\": y[1] is not a finite number");
  Figure bars("bars");
  bars.Add("", "", "").ErrorBars("e", {1, 2}, {1, 2}, {0.1});
  refused(bars, kSvg, "series \"e\": lo has 1 values, x has 2");
  Figure empty("empty");
  empty.Add("", "", "").Line("none", {}, {});
  refused(empty, kPng, "no data in any panel");
  refused(Figure("no panel"), kPng, "no panel");
  Figure range("range");
  range.Add("", "", "").x_range = Range{1, 1};
  range.panels[0].Points("p", {1}, {1});
  refused(range, kPng, "finite min < max");
  refused(Simple("format"), 8, "no known format");
  Figure tiny("tiny", 10, 10);
  tiny.Add("", "", "").Points("p", {1}, {1});
  refused(tiny, kPng, "outside [100, 10000]");
}

TEST_F(PlotTest, ParsesFormatLists) {
  EXPECT_EQ(ParseFormats("png"), static_cast<unsigned>(kPng));
  EXPECT_EQ(ParseFormats("svg,pdf,png"), static_cast<unsigned>(kPng | kSvg | kPdf));
  EXPECT_THROW(ParseFormats("png,jpeg"), PlotError);
  EXPECT_THROW(ParseFormats(""), PlotError);
}

TEST_F(PlotTest, PanelsVectorsAndColourBarsInOneFigure) {
  Figure f("grid of panels", 900, 700);
  f.columns = 3;
  for (int k = 0; k < 7; ++k) {
    Axes& a = f.Add("image " + std::to_string(k), "", "");
    a.tick_labels = false;
    a.y_down = a.equal_aspect = true;
    a.x_range = Range{0, 1600};
    a.y_range = Range{0, 1200};
    a.Vectors("", {100, 800}, {100, 600}, {40, -40}, {0, 30});
  }
  Axes& c = f.Add("coloured", "X (m)", "Z (m)");
  c.Coloured("targets", {-1, 0, 1}, {0, 1, 0}, {0.1, 0.5, 0.9}, "σ (mm)");
  const auto written = Write(f, Base("grid"), kSvg | kPng);  // PNG first, then SVG
  ASSERT_EQ(written.size(), 2u);
  const auto texts = SvgTexts(Slurp(written[1]));
  for (int k = 0; k < 7; ++k) EXPECT_NE(FindText(texts, "image " + std::to_string(k)), nullptr) << k;
  EXPECT_NE(FindText(texts, "σ (mm)"), nullptr) << "the colour bar's label";
  EXPECT_EQ(PngSize(Base("grid") + ".png"), std::make_pair(900, 700));
}

TEST_F(PlotTest, ThreadsMayWriteAtOnce) {
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([this, t] {
      for (int k = 0; k < 3; ++k) Write(Simple("thread " + std::to_string(t)), Base("th" + std::to_string(t) + "-" + std::to_string(k)), kPng | kSvg);
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::string b = Base("th" + std::to_string(t) + "-" + std::to_string(k));
      EXPECT_EQ(PngSize(b + ".png"), std::make_pair(640, 400)) << b;
      EXPECT_NE(FindText(SvgTexts(Slurp(b + ".svg")), "thread " + std::to_string(t)), nullptr) << b;
    }
}
