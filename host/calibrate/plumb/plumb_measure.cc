// Line measurement in plumb-line images: see plumb_measure.h.
#include "calibrate/plumb/plumb_measure.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace cib::calibrate::plumb {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  const double hi = v[m];
  if (v.size() % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}

// Length of the run of set pixels through each pixel of a binary mask, along rows (horizontal)
// or along columns.
cv::Mat RunLengths(const cv::Mat& mask, bool along_rows) {
  cv::Mat m = along_rows ? mask : mask.t();
  cv::Mat runs(m.size(), CV_32S, cv::Scalar(0));
  for (int r = 0; r < m.rows; ++r) {
    const uchar* p = m.ptr<uchar>(r);
    int* q = runs.ptr<int>(r);
    int start = -1;
    for (int c = 0; c <= m.cols; ++c) {
      const bool on = c < m.cols && p[c];
      if (on && start < 0) start = c;
      if (!on && start >= 0) {
        for (int k = start; k < c; ++k) q[k] = c - start;
        start = -1;
      }
    }
  }
  return along_rows ? runs : cv::Mat(runs.t());
}

// Least-squares polynomial a(b) of the given degree on b normalised to [-1, 1] over [b0, b1].
struct Poly {
  double b_mid = 0, b_half = 1;
  Eigen::VectorXd c;
  double operator()(double b) const {
    const double x = (b - b_mid) / b_half;
    double y = 0.0, p = 1.0;
    for (int i = 0; i < c.size(); ++i, p *= x) y += c(i) * p;
    return y;
  }
};
Poly FitPoly(const std::vector<double>& b, const std::vector<double>& a, const std::vector<double>& w, int degree,
             double b0, double b1) {
  Poly p;
  p.b_mid = 0.5 * (b0 + b1);
  p.b_half = std::max(1.0, 0.5 * (b1 - b0));
  const int n = static_cast<int>(b.size());
  degree = std::max(0, std::min(degree, n - 1));
  Eigen::MatrixXd A(n, degree + 1);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const double x = (b[i] - p.b_mid) / p.b_half, s = std::sqrt(w[i]);
    double q = 1.0;
    for (int k = 0; k <= degree; ++k, q *= x) A(i, k) = s * q;
    y(i) = s * a[i];
  }
  p.c = A.colPivHouseholderQr().solve(y);
  return p;
}

struct Sample {
  double b = 0, a = 0, sigma = 0, weight_sum = 0;
  bool ok = true;
};

}  // namespace

std::string MeasuredLine::Describe() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "line %d of %s (%s, at %s = %.0f)", index, image.c_str(),
                vertical ? "vertical" : "horizontal", vertical ? "u" : "v", position_px);
  return buf;
}

std::string PlumbMeasureOptions::Check() const {
  if (polarity != "auto" && polarity != "dark" && polarity != "bright")
    return "polarity: must be \"auto\", \"dark\" or \"bright\"";
  if (!(step_px >= 1.0)) return "step: must be >= 1 px";
  if (!(min_length > 0.0 && min_length <= 1.0)) return "min-length: must be in (0, 1]";
  if (!(max_width_px >= 1.0)) return "max-width: must be >= 1 px";
  if (!(threshold_sigma > 0.0)) return "threshold: must be > 0";
  return "";
}

double EstimateNoise(const cv::Mat& grey) {
  std::vector<double> d;
  d.reserve(static_cast<size_t>(grey.rows) * grey.cols / 4 + 1);
  for (int v = 0; v < grey.rows; v += 2) {
    const uchar* p = grey.ptr<uchar>(v);
    for (int u = 0; u + 1 < grey.cols; u += 2) d.push_back(double(p[u + 1]) - double(p[u]));
  }
  // The difference of two pixels has sigma sqrt(2) sigma_n. Start from its MAD (coarse: the grey
  // levels are integers), then the RMS of the differences within 3.5 sigma (lines and edges are
  // outliers), corrected for the truncation (variance factor 0.99389 at 3.5 sigma).
  std::vector<double> a(d.size());
  for (size_t i = 0; i < d.size(); ++i) a[i] = std::abs(d[i]);
  double s = std::max(1.4826 * Median(a), 0.5);
  for (int it = 0; it < 4; ++it) {
    double sum2 = 0;
    size_t n = 0;
    for (double x : d)
      if (std::abs(x) < 3.5 * s) {
        sum2 += x * x;
        ++n;
      }
    if (n == 0) break;
    s = std::sqrt(sum2 / n / 0.99389);
  }
  // Quantisation keeps it at least 1/sqrt(12).
  return std::max(s / std::sqrt(2.0), 0.3);
}

ImageLines MeasurePlumbImage(const cv::Mat& grey_in, const std::string& name, int image_index,
                             const PlumbMeasureOptions& options) {
  if (grey_in.empty() || grey_in.type() != CV_8UC1) throw std::invalid_argument(name + ": not an 8-bit grey image");
  ImageLines out;
  out.image = name;
  out.width = grey_in.cols;
  out.height = grey_in.rows;
  out.noise_grey = EstimateNoise(grey_in);
  const double sn = out.noise_grey;
  cv::Mat img;
  grey_in.convertTo(img, CV_32F);

  // Background removal: black-hat for dark lines, top-hat for bright ones.
  const int k = 2 * static_cast<int>(std::ceil(options.max_width_px)) + 1;
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
  cv::Mat black, top;
  cv::morphologyEx(img, black, cv::MORPH_BLACKHAT, disc);
  cv::morphologyEx(img, top, cv::MORPH_TOPHAT, disc);
  auto peak = [](const cv::Mat& r) {  // 99.9th percentile
    std::vector<float> v(r.begin<float>(), r.end<float>());
    const size_t m = v.size() - 1 - v.size() / 1000;
    std::nth_element(v.begin(), v.begin() + m, v.end());
    return static_cast<double>(v[m]);
  };
  const double peak_black = peak(black), peak_top = peak(top);
  bool dark = options.polarity == "dark";
  if (options.polarity == "auto") dark = peak_black >= peak_top;
  out.polarity = dark ? "dark" : "bright";
  const cv::Mat& response = dark ? black : top;
  const double thr = std::max(options.threshold_sigma * sn, 0.3 * (dark ? peak_black : peak_top));
  cv::Mat mask = response > thr;

  // Split the mask by direction: a pixel of a vertical line has a short horizontal run and a
  // longer vertical one. Crossings (long both ways) belong to neither.
  const cv::Mat hrun = RunLengths(mask, true), vrun = RunLengths(mask, false);
  const int max_w = static_cast<int>(std::ceil(options.max_width_px));
  cv::Mat mask_v(mask.size(), CV_8U, cv::Scalar(0)), mask_h(mask.size(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < mask.rows; ++v)
    for (int u = 0; u < mask.cols; ++u) {
      if (!mask.at<uchar>(v, u)) continue;
      const int h = hrun.at<int>(v, u), vr = vrun.at<int>(v, u);
      if (h <= max_w && vr >= h) mask_v.at<uchar>(v, u) = 255;
      else if (vr <= max_w && h > vr) mask_h.at<uchar>(v, u) = 255;
    }
  const int min_len = static_cast<int>(options.min_length * std::min(out.width, out.height));

  // Group each direction's pixels, bridging the gaps a crossing line leaves; keep long groups.
  struct Groups {
    cv::Mat labels, stats, kept_mask;
    std::vector<int> kept;
  } groups[2];
  for (int dir = 0; dir < 2; ++dir) {
    const bool vertical = dir == 0;
    const cv::Mat& own = vertical ? mask_v : mask_h;
    Groups& g = groups[dir];
    cv::Mat bridged, centroids;
    const cv::Mat kernel = vertical ? cv::Mat::ones(2 * max_w + 3, 1, CV_8U) : cv::Mat::ones(1, 2 * max_w + 3, CV_8U);
    cv::morphologyEx(own, bridged, cv::MORPH_CLOSE, kernel);
    const int n = cv::connectedComponentsWithStats(bridged, g.labels, g.stats, centroids, 8, CV_32S);
    std::vector<uchar> keep(n, 0);
    for (int c = 1; c < n; ++c) {
      const int len = vertical ? g.stats.at<int>(c, cv::CC_STAT_HEIGHT) : g.stats.at<int>(c, cv::CC_STAT_WIDTH);
      if (len >= min_len) {
        g.kept.push_back(c);
        keep[c] = 1;
      }
    }
    g.kept_mask = cv::Mat(mask.size(), CV_8U, cv::Scalar(0));
    for (int v = 0; v < mask.rows; ++v)
      for (int u = 0; u < mask.cols; ++u)
        if (own.at<uchar>(v, u) && keep[g.labels.at<int>(v, u)]) g.kept_mask.at<uchar>(v, u) = 255;
  }

  for (int dir = 0; dir < 2; ++dir) {
    const bool vertical = dir == 0;
    const cv::Mat& own = groups[dir].kept_mask;
    const cv::Mat& labels = groups[dir].labels;
    const cv::Mat& stats = groups[dir].stats;
    // Samples whose window comes near a line of the other direction (a crossing) are rejected.
    cv::Mat near_other;
    cv::dilate(groups[1 - dir].kept_mask, near_other,
               cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * max_w + 1, 2 * max_w + 1)));
    // Accessors in the line's own frame: a across the line, b along it.
    const int n_a = vertical ? out.width : out.height, n_b = vertical ? out.height : out.width;
    auto grey_at = [&](int a, int b) { return vertical ? img.at<float>(b, a) : img.at<float>(a, b); };
    auto other_at = [&](int a, int b) { return vertical ? near_other.at<uchar>(b, a) : near_other.at<uchar>(a, b); };
    std::vector<MeasuredLine> found;
    for (int c : groups[dir].kept) {
      const int bw = stats.at<int>(c, cv::CC_STAT_WIDTH), bh = stats.at<int>(c, cv::CC_STAT_HEIGHT);
      const int x0 = stats.at<int>(c, cv::CC_STAT_LEFT), y0 = stats.at<int>(c, cv::CC_STAT_TOP);
      // The component's own pixels, as (a, b) with their response as weight.
      std::vector<double> pa, pb, pw;
      for (int v = y0; v < y0 + bh; ++v)
        for (int u = x0; u < x0 + bw; ++u)
          if (labels.at<int>(v, u) == c && own.at<uchar>(v, u)) {
            pa.push_back(vertical ? u : v);
            pb.push_back(vertical ? v : u);
            pw.push_back(response.at<float>(v, u));
          }
      if (pa.size() < 10) continue;
      const double b0 = *std::min_element(pb.begin(), pb.end()), b1 = *std::max_element(pb.begin(), pb.end());
      const double width_est = static_cast<double>(pa.size()) / (b1 - b0 + 1.0);
      const Poly centre = FitPoly(pb, pa, pw, 3, b0, b1);
      double spread = 0.0;
      for (size_t i = 0; i < pa.size(); ++i) spread = std::max(spread, std::abs(pa[i] - centre(pb[i])));
      if (spread > 3.0 * width_est + 4.0) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "%s: a %s structure near %s = %.0f is not a thin line (%.0f px wide): skipped",
                      name.c_str(), vertical ? "vertical" : "horizontal", vertical ? "u" : "v", centre(0.5 * (b0 + b1)),
                      spread);
        out.warnings.push_back(buf);
        continue;
      }
      // Sample across the line on every step-th row (column).
      const int h = std::max(3, static_cast<int>(std::ceil(1.5 * width_est)) + 2);
      const int side = 4;
      const double margin = std::max(6.0, 2.0 * width_est);
      MeasuredLine line;
      line.image = name;
      line.image_index = image_index;
      line.vertical = vertical;
      line.position_px = centre(0.5 * (b0 + b1));
      std::vector<Sample> samples;
      for (double bf = b0 + margin; bf <= b1 - margin; bf += options.step_px) {
        const int b = static_cast<int>(std::lround(bf));
        if (b < 0 || b >= n_b) continue;
        Sample s;
        s.b = b;
        double c_est = centre(b);
        for (int pass = 0; pass < 2 && s.ok; ++pass) {
          const int a0 = static_cast<int>(std::lround(c_est));
          if (a0 - h - side < 0 || a0 + h + side >= n_a) {
            s.ok = false;
            break;
          }
          std::vector<double> left, right;
          for (int i = 1; i <= side; ++i) {
            left.push_back(grey_at(a0 - h - i, b));
            right.push_back(grey_at(a0 + h + i, b));
          }
          const double bl = Median(left), br = Median(right), bg = 0.5 * (bl + br);
          if (std::abs(bl - br) > 5.0 * sn + 0.1 * std::abs(thr)) s.ok = false;
          double sw = 0, swa = 0;
          for (int a = a0 - h; a <= a0 + h; ++a) {
            const double w = dark ? bg - grey_at(a, b) : grey_at(a, b) - bg;
            sw += w;
            swa += w * a;
            if (other_at(a, b)) s.ok = false;  // a crossing line inside the window
          }
          if (!(sw > 0.0)) {
            s.ok = false;
            break;
          }
          const double cen = swa / sw;
          double s2 = 0, s1 = 0;
          for (int a = a0 - h; a <= a0 + h; ++a) {
            s2 += (a - cen) * (a - cen);
            s1 += (a - cen);
          }
          // The background is the mean of two medians of `side` pixels: sigma ~ 1.25 sn / sqrt(2 side).
          const double sbg = 1.25 * sn / std::sqrt(2.0 * side);
          s.sigma = std::sqrt(sn * sn * s2 + sbg * sbg * s1 * s1) / sw;
          s.a = cen;
          s.weight_sum = sw;
          c_est = cen;
        }
        samples.push_back(s);
      }
      // Faint samples (gaps) and outliers along the line.
      std::vector<double> sums;
      for (const auto& s : samples)
        if (s.ok) sums.push_back(s.weight_sum);
      const double med_sum = Median(sums);
      for (auto& s : samples)
        if (s.ok && s.weight_sum < 0.5 * med_sum) s.ok = false;
      for (int it = 0; it < 3; ++it) {
        std::vector<double> b, a, w;
        std::vector<double> sig;
        for (const auto& s : samples)
          if (s.ok) {
            b.push_back(s.b);
            a.push_back(s.a);
            w.push_back(1.0 / (s.sigma * s.sigma));
            sig.push_back(s.sigma);
          }
        if (b.size() < 8) break;
        const Poly p = FitPoly(b, a, w, 5, b0, b1);
        std::vector<double> res;
        for (size_t i = 0; i < b.size(); ++i) res.push_back(std::abs(a[i] - p(b[i])));
        const double scale = std::max(1.4826 * Median(res), Median(sig));
        bool changed = false;
        for (auto& s : samples)
          if (s.ok && std::abs(s.a - p(s.b)) > 4.0 * scale) {
            s.ok = false;
            changed = true;
          }
        if (!changed) break;
      }
      for (const auto& s : samples) {
        if (!s.ok) {
          ++line.rejected;
          continue;
        }
        PlumbPoint pt;
        pt.u_px = vertical ? s.a : s.b;
        pt.v_px = vertical ? s.b : s.a;
        pt.sigma_px = s.sigma;
        line.points.push_back(pt);
      }
      if (line.points.size() >= 8) found.push_back(line);
    }
    std::sort(found.begin(), found.end(),
              [](const MeasuredLine& x, const MeasuredLine& y) { return x.position_px < y.position_px; });
    for (auto& l : found) {
      l.index = static_cast<int>(out.lines.size()) + 1;
      out.lines.push_back(l);
    }
  }
  return out;
}

std::vector<ImageLines> MeasurePlumbFolder(const std::string& dir, const PlumbMeasureOptions& options) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::runtime_error(dir + ": no images (*.png, *.jpg, *.tif) in the folder");
  std::vector<ImageLines> out;
  for (size_t i = 0; i < files.size(); ++i) {
    const cv::Mat grey = cv::imread(files[i].string(), cv::IMREAD_GRAYSCALE);
    if (grey.empty()) throw std::runtime_error(files[i].string() + ": cannot read the image");
    out.push_back(MeasurePlumbImage(grey, files[i].filename().string(), static_cast<int>(i), options));
  }
  return out;
}

}  // namespace cib::calibrate::plumb
