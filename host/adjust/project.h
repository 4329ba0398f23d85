// The adjustment's view of its input and output: the typed cib-project/1 and cib-result/1 of
// host/project (project/project.h, project/result.h), named in this namespace.
#ifndef CIB_ADJUST_PROJECT_H
#define CIB_ADJUST_PROJECT_H

#include "project/project.h"
#include "project/result.h"

namespace cib::adjust {

using project::BlockModel;
using project::BlockPrior;
using project::BlockSpec;
using project::DistanceSpec;
using project::HousingSpec;
using project::ImageSpec;
using project::InputError;
using project::LoadProject;
using project::ModelName;
using project::ObservationSpec;
using project::ParseProject;
using project::PointSpec;
using project::Project;
using project::ProjectDocument;
using project::ProjectToJson;
using project::SaveProject;
using project::SetupCount;
using project::SetupPrior;
using project::SetupSpec;

}  // namespace cib::adjust

#endif  // CIB_ADJUST_PROJECT_H
