#pragma once

#include <yaml-cpp/yaml.h>

#include "tools/scenegen/impairments.h"
#include "tools/scenegen/scene_reader.h"

namespace stepguard::scenegen {

// Reads a scene file's `impairments:` section over out (keys left out keep their value);
// a relative texture_image is taken from the reader's base folder and made absolute, so
// the scene.yaml written beside a walk renders the same walk from anywhere.
void read_impairments(const Reader& r, const YAML::Node& node, Impairments& out);

// Writes the section, only the fields that differ from the ideal rig's, so an unimpaired
// scene's file has none; writes nothing at all when every field is the default.
void emit_impairments(YAML::Emitter& e, const Impairments& impairments);

}  // namespace stepguard::scenegen
