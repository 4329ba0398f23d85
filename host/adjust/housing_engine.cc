// The flat-port housing in the adjustment (housing.h): what the engine supports of it, the status of
// every ray through the port, and the housing in cib-result/1. The costs are in housing_costs.h;
// the problem builder adds the housing block (estimate) and passes the port to every observation.
#include "adjustment.h"
#include "housing_costs.h"

namespace cib::adjust {

// Called from CheckRefraction (the constructor, before Build): the housing block at its initial
// values, the combinations refused, and every ray through the port at the initial values (a point
// not beyond the outer glass surface is rejected with kPointBehindPort, like a ray an interface
// cannot refract).
void Adjustment::CheckHousing() {
  const Project& p = project_;
  housing_ = HousingBlock(p.housing.port);
  if (p.housing.estimated() && !p.camera_estimate.empty())
    throw InputError("housing.estimate",
                     "estimating the housing together with the camera (camera.estimate) is not supported; "
                     "fix the housing or the camera");
  RejectRays(HousingStatuses());
}

std::vector<refraction::RefractionStatus> Adjustment::HousingStatuses() const {
  const Project& p = project_;
  const refraction::FlatPort port = PortWithBlock(p.housing.port, housing_.data());
  std::vector<refraction::RefractionStatus> st(p.observations.size(), refraction::RefractionStatus::kOk);
  for (size_t o = 0; o < p.observations.size(); ++o) {
    const ObservationSpec& ob = p.observations[o];
    const ImageRef ref = image_index_.at(ob.image);
    st[o] = CheckHousingObservation(port, ImagePose(ref.block, ref.image), points_[point_index_.at(ob.point)].data());
  }
  return st;
}

// The project's housing object; with `estimate`, the adjusted values replace the initial ones and
// "sigma" holds their a-posteriori sigmas (null without statistics).
nlohmann::json Adjustment::HousingResultJson(bool with_sigma) const {
  nlohmann::json j = nlohmann::json::parse(project_.housing_json);
  if (!project_.housing.estimated() || !j.is_object()) return j;
  const std::vector<std::string> names = HousingBlockNames();
  const bool sigma = with_sigma && ParamIndex(housing_.data()) >= 0;
  nlohmann::json sig = nlohmann::json::object();
  for (int k : HousingFreeIndices(project_.housing)) {
    j[names[k]] = housing_[k];
    sig[names[k]] = sigma ? nlohmann::json(Sigma(housing_.data(), k)) : nlohmann::json(nullptr);
  }
  j["sigma"] = sig;
  return j;
}

}  // namespace cib::adjust
