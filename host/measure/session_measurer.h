// Measurement of a station session, frame by frame as the frames arrive.
//
//   SessionMeasurer m(meta);
//   for each frame: FrameQuality q = m.AddFrame(image_id, grey);   // measured at once
//   m.BlockComplete("I")  -> true after the block's last frame; its observations are final then
//   m.Project()           -> cib-project/1 for `cib adjust`; m.Qualities() -> per-frame records
//
// Per frame (at arrival): exposure checks (black, saturated), coded targets (coded_detector.h),
// edge blur, mean sigma. Per block (at its last frame): the stop check. Every image point is
// triangulated from the block's other frames with the station's nominal geometry and projected
// back into the frame; a frame whose points land far from where they are seen (median error
// above a fraction of the image shift of one stop) shows another stop than its metadata says.
// The worst such frame is set aside and the check repeated. A frame with any flag contributes
// no observations: bad frames are reported, never turned into silent wrong observations.
#ifndef CIB_MEASURE_SESSION_MEASURER_H
#define CIB_MEASURE_SESSION_MEASURER_H

#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>

#include <map>
#include <string>
#include <vector>

#include "measure/coded_detector.h"
#include "measure/guided_matcher.h"
#include "measure/session_meta.h"

namespace cib::measure {

struct MeasureOptions {
  CodedOptions coded;
  GuidedOptions guided;              // uncoded and retro targets (guided_matcher.h)
  double black_grey = 12;            // frame is "black" if 95 % of its pixels are below this grey
  double saturated_fraction = 0.2;   // frame is "saturated" above this fraction of pixels >= 254
  double clipped_grey = 252;         // a target whose white surround reaches this is noted as clipped
  double max_blur_sigma_px = 1.6;    // frame is "blurred" if its median edge sigma exceeds this (px)
  double stop_check_fraction = 0.3;  // wrong stop: median back-projection error > this x one stop's shift
  double min_sigma_px = 0.005;       // floor for an observation's sigma (px)
  double min_intersection_deg = 1.0; // first triangulation: rays of a point must meet at this angle
  double max_first_residual_px = 40; // ... and the point must project this near its observations
  // Throws MeasureError naming the option and its value when one is outside what it can mean.
  void Check() const;
};

// One image observation.
struct Observation {
  std::string image, point;
  double u = 0, v = 0;      // pixel coordinates
  double sigma_px = 0;      // precision estimate of the centre (px)
  double diameter_px = 0;   // circle size in the image
};

// Quality record of a frame.
struct FrameQuality {
  std::string image;
  double mean_grey = 0;
  double saturated_fraction = 0;
  int codes_read = 0;            // markers whose code was read
  int targets_found = 0;         // targets measured (code known in the session, circle fitted)
  int targets_rejected = 0;      // measured but rejected (fit, clipped, unknown code)
  double mean_sigma_px = 0;
  double blur_sigma_px = 0;      // median edge spread (Gaussian sigma, px)
  double stop_check_px = -1;     // median back-projection error of the stop check (px), -1 unchecked
  double alpha_offset_deg = 0;   // alpha the frame fits best, minus its nominal alpha (if wrong stop)
  std::vector<std::string> flags;  // "unreadable", "black", "saturated", "blurred", "wrong_stop", "no_targets",
                                   // "wrong_size"
  std::vector<std::string> notes;  // per-target rejections ("P07: ragged edge")
  bool usable() const;
};

class SessionMeasurer {
 public:
  explicit SessionMeasurer(SessionMeta meta, MeasureOptions options = {});

  // Measures one frame (CV_8UC1). Throws MeasureError for an image id not in the metadata.
  FrameQuality AddFrame(const std::string& image_id, const cv::Mat& grey);
  // Records a frame that could not be read (flag "unreadable", the reason as its note).
  FrameQuality AddUnreadable(const std::string& image_id, const std::string& reason);
  bool BlockComplete(const std::string& block_id) const;

  // Quality records of the frames measured so far (stop-check results included once the block is complete).
  std::vector<FrameQuality> Qualities() const;
  // Observations of usable frames so far.
  std::vector<Observation> Observations() const;
  // cib-project/1 ready for `cib adjust`: camera, blocks (nominal values, usable images), points
  // (first triangulation), observations with sigma, distances; plus "measurement": per-frame quality.
  nlohmann::json Project() const;

  const SessionMeta& meta() const { return meta_; }

 private:
  struct FrameState {
    int block = -1, image = -1;
    FrameQuality quality;
    std::vector<Observation> obs;
  };
  FrameQuality Store(FrameState st);  // keep a measured frame; block checks when its block is complete
  void CheckStops(int block);
  void RunGuided();
  double StopResidual(const FrameState& f, int block, double alpha_deg, const std::vector<const FrameState*>& others) const;

  SessionMeta meta_;
  MeasureOptions opt_;
  std::map<std::string, FrameState> frames_;  // by image id
  std::vector<std::string> order_;            // arrival order
  // Uncoded targets: frames and blobs kept until the session is complete (both blocks are
  // needed for the I/II correspondences), then the guided procedure.
  bool has_uncoded_ = false;
  std::map<std::string, GuidedFrame> guided_frames_;
  std::vector<Observation> guided_obs_;
  nlohmann::json guided_report_;
};

}  // namespace cib::measure

#endif
