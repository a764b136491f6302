#pragma once
/// @file
/// The MPC as a block of the DCS (thesis chapter 4, "MPC in the DCS"; docs/mpc.md "The MPC
/// block"): a DCS configuration's `"mpc": [{...}]` entry runs a controller file's MPC beside
/// (or instead of) the PI loops, on the tag table, at the controller's sample.
///
/// A block named P with controller inputs u…, controlled outputs z… declares
///
///   P.mode          int   0 manual, 1 auto (writable)
///   P.<z>_sp        real  the set point of z, in z's unit (writable: a chart writes or ramps it)
///   P.<z>_pv        real  z as measured at the last sample (read-only)
///   P.<z>_pred      real  z predicted at the end of the prediction horizon (read-only)
///   P.<u>_out       real  the input to u (written by the block in auto, by the operator in
///                         manual, within u's limits in the controller file)
///   P.iterations    int   the QP's iterations at the last sample
///   P.solve_us      real  the last sample's controller time (observer + QP) [µs]
///   P.active        int   the QP's active constraint rows at the last sample
///   P.status        int   the QP's status (mpc::QpStatus: 0 optimal, …)
///   P.fallback      int   0 none, 1 output constraints softened, 2 last input held
///   P.alarm         bool  raised while the sample needed a fallback or a measurement was bad
///
/// Every sample (at start + k·h): the measured tags are read (a bad one, or one that is not
/// finite, makes the sample a held one: the input stays, P.alarm rises); the controller's
/// Update gives the input. In auto it is written to P.<u>_out and drives u. In manual the
/// operator's P.<u>_out drives u, the controller runs on (its observer sees the applied input,
/// Controller::Track), and the set points follow the measured z (set point tracking), so the
/// return to auto is bumpless.

#include <memory>
#include <string>

#include "plants/dcs.h"

namespace gradeflow::mpc {

/// The plants::DcsBlockFactory of the MPC: makes the block of an `"mpc"` entry. Its JSON:
///   {"name": "MPC", "description": "...", "mode": "auto"|"manual",
///    "controller": {controller file's JSON} | "path/to/controller.json"}
/// @throws std::invalid_argument naming the field and what is wrong, or what does not fit the
///   plant (an input, measured or controlled name it does not have, a different plant).
std::unique_ptr<plants::DcsBlock> MakeDcsBlock(const plants::DcsBlockConfig& config,
                                               const plants::Plant& plant, tags::TagTable* table);

}  // namespace gradeflow::mpc
