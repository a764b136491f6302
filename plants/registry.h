#pragma once
/// @file
/// The plant factory: plants by name and configuration, optionally with scaled parameters
/// (model mismatch for robustness tests). The plants are listed in an explicit table in
/// registry.cc (no static-initialization registration: it is unreliable from a static library).

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "plants/plant.h"

namespace gradeflow::plants {

/// Builds a plant. An empty `config` is the plant's default configuration. Each scaling
/// multiplies one parameter (in order; the same parameter twice multiplies twice); the plant
/// records them (Plant::scalings()). Grades are computed from the scaled model, so a scaled
/// plant has its own stationary points.
/// @throws std::invalid_argument for an unknown plant, configuration or parameter, or a
///   non-finite factor; the message names what is wrong and lists what is known.
std::unique_ptr<Plant> MakePlant(std::string_view name, std::string_view config = {},
                                 const std::vector<ParameterScaling>& scalings = {});

/// The registered plant names, in table order.
std::vector<std::string> PlantNames();

/// A plant's configuration names; the first is the default.
/// @throws std::invalid_argument for an unknown plant.
std::vector<std::string> Configs(std::string_view name);

/// Parses "a1*1.05" (parameter `*` factor; blanks around either are allowed).
/// @throws std::invalid_argument for anything else, naming the text.
ParameterScaling ParseScaling(std::string_view text);

}  // namespace gradeflow::plants
