// The default scene, modelled on the thesis's Experiment I (5.3.1): 43 coded targets on 15 poles
// at 2-22 m from the station, distributed evenly in distance and all around it, facing the centre,
// at several heights; a ~2 m scale bar (two coded targets) at 6 m; a 1280x1024 camera with mild
// distortion; two blocks of 30 stops of 12 deg, block II turned 180 deg. Target sizes grow with
// distance (as the thesis's 30/60/100 mm cardboard targets did) so that circles are 14-24 px across.
// tools/scenes/experiment1.json is this scene written out by `cib render --write-default-scene`.
#ifndef CIB_RENDER_DEFAULT_SCENE_H
#define CIB_RENDER_DEFAULT_SCENE_H

#include "render/scene.h"

namespace cib::render {

Scene DefaultScene();

}  // namespace cib::render

#endif
