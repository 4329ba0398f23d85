// Measurement of straight lines in plumb-line images (thesis 5.4): "the centre of the lines were
// observed from images by means of centroid computation of gray-levels in the transversal
// direction; samples of the centroid locations were observed at evenly separated points along the
// line".
//
// Detection: a morphological black-hat (dark lines) or top-hat (bright lines) with a disc larger
// than the line width removes the background and its shading; a threshold at a multiple of the
// image noise and 8-connected components give one candidate per line; components shorter than
// min_length are dropped. A component runs "vertically" or "horizontally" by its bounding box; a
// cubic through its pixels predicts the line centre.
//
// Centroids: a vertical line is sampled on every step-th image row, a horizontal one on columns:
// across a straight band a row cuts a segment symmetric about the centre line, so the centroid on
// raw pixel values (no interpolation) is unbiased. The window is centred on the prediction, then
// on the first centroid; the background is the median of a few pixels on each side of it; weights
// are the background-subtracted grey levels. The centroid's sigma follows from the image noise:
// sigma_c^2 = sigma_n^2 sum (u_k - c)^2 / (sum w)^2 (plus the background's share).
// Rejected: samples near the line's ends or the image border, samples whose two background sides
// differ (another line, a crossing, an edge), samples too faint (a gap), and samples more than 4
// sigma (robust) off a 5th-degree polynomial along the line.
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_MEASURE_H
#define CIB_CALIBRATE_PLUMB_PLUMB_MEASURE_H

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace cib::calibrate::plumb {

// One centroid: pixel coordinates (u column, v row). The centroid is measured across the line
// (along u for a vertical line, along v for a horizontal one); the other coordinate is exact.
struct PlumbPoint {
  double u_px = 0.0, v_px = 0.0;
  double sigma_px = 0.0;  // a-priori sigma of the measured coordinate (px)
};

struct MeasuredLine {
  std::string image;        // image name
  int image_index = 0;      // index of the image in the session
  int index = 0;            // line number within its image (sorted by position across the frame)
  bool vertical = true;     // runs along v (centroids along u) or along u (centroids along v)
  double position_px = 0;   // u (vertical) or v (horizontal) at the middle of the line
  std::vector<PlumbPoint> points;
  int rejected = 0;         // samples rejected (ends, crossings, gaps, outliers)
  // A name users can find in the image: "line 3 of plumb-01.png (vertical, at u = 412)".
  std::string Describe() const;
};

struct PlumbMeasureOptions {
  std::string polarity = "auto";  // "dark" lines on bright, "bright" on dark, or "auto"
  double step_px = 4.0;           // spacing of the samples along the line (px)
  double min_length = 0.25;       // shortest line kept, as a fraction of the shorter image side
  double max_width_px = 12.0;     // widest line the detector expects (px)
  double threshold_sigma = 6.0;   // detection threshold (multiples of the image noise)
  std::string Check() const;      // empty if valid, otherwise "field: problem"
};

struct ImageLines {
  std::string image;
  int width = 0, height = 0;
  double noise_grey = 0.0;        // estimated image noise (grey levels)
  std::string polarity;           // the polarity used ("dark" or "bright")
  std::vector<MeasuredLine> lines;
  std::vector<std::string> warnings;  // e.g. components that are not thin lines
};

// Image noise sigma (grey levels) from the differences of horizontal neighbours (robust RMS).
double EstimateNoise(const cv::Mat& grey);
// Detects and measures the lines of one 8-bit grey image.
ImageLines MeasurePlumbImage(const cv::Mat& grey, const std::string& name, int image_index,
                             const PlumbMeasureOptions& options);
// Reads every *.png / *.jpg / *.tif of dir (sorted by name) and measures it. Throws
// std::runtime_error naming the folder when it holds no image.
std::vector<ImageLines> MeasurePlumbFolder(const std::string& dir, const PlumbMeasureOptions& options);

}  // namespace cib::calibrate::plumb

#endif
