#pragma once
/// @file
/// The description of a DCS controller block for the operator interface (host::BlockView):
/// what the MPC is and its unconstrained loop's frequency response on its design model.

#include "host/views.h"
#include "plants/dcs.h"

namespace gradeflow::host {

/// @throws std::invalid_argument (or nlohmann::json's exceptions) for a block whose JSON or
///   controller does not read; the simulator has made the same block before, so it does not.
BlockView MakeBlockView(const plants::DcsBlockConfig& block);

}  // namespace gradeflow::host
