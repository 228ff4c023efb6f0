#pragma once

#include <string>
#include <vector>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

// A named scene with the paper's default mount: demo-walk, flat-floor, curb-4cm,
// curb-12cm, curb-18cm, angled-curb-30deg, stairs-down, low-texture-stairs, noisy-stairs.
// Throws SceneError for an unknown name.
Scene preset(const std::string& name);

// The presets' names, in a stable order.
std::vector<std::string> preset_names();

}  // namespace stepguard::scenegen
