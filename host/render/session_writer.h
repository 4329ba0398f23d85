// Renders a whole two-block station session into a folder, the layout `cib measure` reads:
//   DIR/session.json  "cib-session/1": camera, per block the station's nominal initial values
//                     (omega, phi, kappa, radius) and per image its id, stop, nominal alpha and
//                     file; the target list (point id, kind, ArUco code) without coordinates;
//                     the calibrated distances (scale bar: true length plus a calibration error
//                     drawn with the distance's sigma)
//   DIR/<image>.png   8-bit grey frames, <image> = "<block>-<stop>" ("I-00" ... "II-29")
//   DIR/truth.json    "cib-project/1" with the true block values, true alphas, true point
//                     coordinates and, as observations, the exact noise-free centres of every
//                     visible target (extra field "diameter_px"); per-frame truth extras in "frames"
#ifndef CIB_RENDER_SESSION_WRITER_H
#define CIB_RENDER_SESSION_WRITER_H

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "render/frame_renderer.h"
#include "render/render_budget.h"
#include "render/scene.h"

namespace cib::render {

struct SessionOptions {
  std::optional<double> noise_grey;  // overrides scene.imaging.noise_grey
  std::optional<double> blur_px;     // overrides scene.imaging.blur_px
  uint64_t seed = 1;                 // noise, exposure and alpha jitter
};

// One frame of a rendered session, in shooting order.
struct SessionFrame {
  std::string image_id;
  int block = 0;                  // index into scene.blocks
  int stop = 0;
  double nominal_alpha_deg = 0;   // what the station reports
  double true_alpha_deg = 0;      // where the bar really was
  double gain = 1;
  RenderedFrame frame;
};

// The work of rendering the session (render_budget.h).
RenderWork SessionWork(const Scene& scene, const SessionOptions& options);
// The overrides alone (noise 0 .. 255, blur >= 0: `cib render --noise, --blur`); throws SceneError.
void CheckOverrides(const SessionOptions& options);
// The overrides and the render budget of the session; RenderSession calls it first.
void CheckSessionOptions(const Scene& scene, const SessionOptions& options);

// Renders every frame of every block; calls sink(frame) in shooting order (frames are not kept).
// Returns the truth document (cib-project/1) and fills session_meta with the cib-session/1 document.
nlohmann::json RenderSession(const Scene& scene, const SessionOptions& options,
                             const std::function<void(const SessionFrame&)>& sink, nlohmann::json* session_meta);

// RenderSession into a folder: PNG frames, session.json, truth.json. Creates the folder.
void WriteSession(const Scene& scene, const SessionOptions& options, const std::string& dir);

}  // namespace cib::render

#endif
