// models/patient.yaml's `anatomy:` (ultrasound_params.hpp): tissues by name, organs as a list
// of shapes. Errors "FILE:LINE: anatomy.organs[2].center_mm: expected X, got Y".
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "remedi/sim/ultrasound_params.hpp"

namespace remedi::scenarios {

/// Reads `node` (the anatomy mapping, at key path `key`) of `source`.
sim::AnatomyParams readAnatomy(const YAML::Node& node, const std::string& source,
                               const std::string& key);

}  // namespace remedi::scenarios
