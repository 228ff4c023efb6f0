#pragma once

#include <string>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

// Reads a scene file (the format scene_to_yaml writes). Every key is optional and
// defaults to Scene{}'s value, or to a named preset's with `preset: NAME` at the top;
// unknown keys are errors, so a typo does not silently render the default. Throws
// SceneError with "path:line:column: field: problem".
Scene load_scene_yaml(const std::string& path);

// The same from text already in memory; source names it in error messages.
Scene parse_scene_yaml(const std::string& text, const std::string& source = "<scene>");

// The scene with one setting changed, "KEY=VALUE": KEY a dotted path into the scene
// file's format (impairments.right.cy_px, rig.baseline_m), VALUE YAML. The result is read
// back as a file would be, so an unknown key or a value out of range is a SceneError
// naming the setting.
Scene apply_setting(const Scene& scene, const std::string& setting);

// Every parameter of a scene, in the format load_scene_yaml reads back to the same scene.
std::string scene_to_yaml(const Scene& scene);

}  // namespace stepguard::scenegen
