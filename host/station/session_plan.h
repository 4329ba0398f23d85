// What a session will shoot, worked out before it starts: the stop positions of every block (in
// microsteps, from the station configuration) and the session description that the measurement
// reads ("cib-session/1": camera, nominal block geometry, the images with their planned alpha, the
// targets with their codes, the calibrated distances; docs/measure.md).
#ifndef CIB_STATION_SESSION_PLAN_H
#define CIB_STATION_SESSION_PLAN_H

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "project/target_field.h"
#include "station/session_store.h"
#include "station/station_config.h"

namespace cib::station {

// Stop positions (microsteps) of every block: the explicit list of the configuration, or
// stops_per_block equal steps over one bar revolution in the block direction.
SessionPlan NominalPlanFromConfig(const StationConfig& config);
// The stops the session commands: the nominal ones, or, with a learned drive model that corrects
// stops (config.applied_drive), the microsteps that land nearest their nominal angles.
SessionPlan PlanFromConfig(const StationConfig& config);

// The shortest time a block can take on the MCU clock: its moves (trapezoids, or triangles when too
// short to reach cruise), settle times and shutter pulses (s).
double PhysicalLimitSeconds(const StationConfig& config, const std::vector<int32_t>& stops);

// Image id of stop k of block b ("I-00", "II-29"): the same ids as the renderer and the measurement.
std::string StationImageId(int block, int stop);

// The session description for the measurement: what the session is shot of and with (camera,
// nominal block values, target field: a real site's, or the synthetic camera's scene through
// render::SessionSubjectOf) and the stops of `plan`; each image's alpha is the drive's angle of its
// stop (the learned model's, when the session applies one).
nlohmann::json SessionDescription(const project::SessionSubject& subject, const SessionPlan& plan,
                                  const StationConfig& config);

}  // namespace cib::station

#endif
