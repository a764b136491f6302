#include "plants/simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace gradeflow::plants {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::optional<double> Finite(double v) {
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

bool ParseNumber(std::string_view s, double* out) {
  if (s.empty()) return false;
  std::string t(s);
  if (t[0] == '+') t.erase(0, 1);
  char* end = nullptr;
  *out = std::strtod(t.c_str(), &end);
  return !t.empty() && end == t.c_str() + t.size() && std::isfinite(*out);
}

// A small time tolerance for events that fall on a scan (the scan clock is k·period).
double Eps(double t) { return 1e-9 * std::max(1.0, std::abs(t)); }

}  // namespace

// xoshiro256** (Blackman & Vigna) seeded by splitmix64, and Marsaglia's polar method: the
// sequence depends only on the seed (not on the standard library's distributions).
struct Simulator::Normal {
  explicit Normal(std::uint64_t seed) {
    for (auto& w : s) {
      seed += 0x9e3779b97f4a7c15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t Next() {
    const std::uint64_t result = Rotl(s[1] * 5, 7) * 9;
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = Rotl(s[3], 45);
    return result;
  }
  double Uniform() {  // in (0, 1]
    return (static_cast<double>(Next() >> 11) + 1.0) * 0x1.0p-53;
  }
  // Marsaglia's polar method: two normals per accepted pair, no trigonometry.
  double Gaussian() {
    if (has_spare) {
      has_spare = false;
      return spare;
    }
    double u, v, q;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      q = u * u + v * v;
    } while (q >= 1.0 || q == 0.0);
    const double f = std::sqrt(-2.0 * std::log(q) / q);
    spare = v * f;
    has_spare = true;
    return u * f;
  }
  std::uint64_t s[4]{};
  double spare{0};
  bool has_spare{false};
};

Disturbance ParseDisturbance(std::string_view text) {
  auto fail = [&](const std::string& why) -> Disturbance {
    throw std::invalid_argument("bad disturbance '" + std::string(text) + "': " + why +
                                " (expected TARGET:step:TIME:AMOUNT or "
                                "TARGET:ramp:TIME:RATE[:DURATION], e.g. u1:step:100:+0.2)");
  };
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (;;) {
    const auto colon = text.find(':', start);
    parts.push_back(text.substr(start, colon == std::string_view::npos ? colon : colon - start));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  if (parts.size() < 4 || parts.size() > 5) return fail("wrong number of fields");
  Disturbance d;
  d.target = std::string(parts[0]);
  if (d.target.empty()) return fail("no target");
  if (parts[1] == "step") {
    d.kind = Disturbance::Kind::kStep;
    if (parts.size() != 4) return fail("a step has no duration");
  } else if (parts[1] == "ramp") {
    d.kind = Disturbance::Kind::kRamp;
  } else {
    return fail("the kind must be 'step' or 'ramp'");
  }
  if (!ParseNumber(parts[2], &d.time) || d.time < 0) return fail("the time must be a number >= 0");
  if (!ParseNumber(parts[3], &d.amount)) return fail("the amount must be a number");
  if (parts.size() == 5 && (!ParseNumber(parts[4], &d.duration) || d.duration <= 0))
    return fail("the duration must be a number > 0");
  return d;
}

std::string ToString(const Disturbance& d) {
  char buf[160];
  if (d.kind == Disturbance::Kind::kStep) {
    std::snprintf(buf, sizeof buf, "%s:step:%g:%+g", d.target.c_str(), d.time, d.amount);
  } else if (std::isfinite(d.duration)) {
    std::snprintf(buf, sizeof buf, "%s:ramp:%g:%+g:%g", d.target.c_str(), d.time, d.amount,
                  d.duration);
  } else {
    std::snprintf(buf, sizeof buf, "%s:ramp:%g:%+g", d.target.c_str(), d.time, d.amount);
  }
  return buf;
}

Simulator::PlantTags Simulator::Declare(const Plant& plant, tags::TagTable* table) {
  PlantTags t;
  for (const Quantity& q : plant.states()) {
    t.state.push_back(table->Declare({q.name, ValueType::kReal, q.unit,
                                      q.description + " (measured)", Finite(q.min), Finite(q.max), 0}));
    table->SetReadOnly(t.state.back(), "is measured by the plant");
  }
  for (const Quantity& q : plant.inputs())
    t.input.push_back(table->Declare({q.name, ValueType::kReal, q.unit,
                                      q.description + " (applied; saturates at its range)",
                                      Finite(q.min), Finite(q.max), 0}));
  for (const Quantity& q : plant.outputs()) {
    t.output.push_back(table->Declare({q.name, ValueType::kReal, q.unit, q.description,
                                       Finite(q.min), Finite(q.max), 0}));
    table->SetReadOnly(t.output.back(), "is measured by the plant");
  }
  const auto& limits = plant.state_limits();
  for (std::size_t i = 0; i < limits.size(); ++i) {
    const Quantity& q = plant.states()[i];
    for (int side : {-1, 1}) {
      const StateLimit& l = side < 0 ? limits[i].lower : limits[i].upper;
      if (l.behavior != LimitBehavior::kHoldAndAlarm) continue;
      char desc[160];
      std::snprintf(desc, sizeof desc, "alarm: %s held at its %s limit %g %s", q.name.c_str(),
                    side < 0 ? "lower" : "upper", l.value, q.unit.c_str());
      t.alarms.push_back({table->Declare({l.alarm, ValueType::kBool, "", desc, {}, {}, 0}),
                          static_cast<int>(i), side});
      table->SetReadOnly(t.alarms.back().tag, "is raised by the plant");
    }
  }
  return t;
}

void Simulator::DeclarePlantTags(const Plant& plant, tags::TagTable* table) { Declare(plant, table); }

Simulator::Simulator(const Plant& plant, const DcsConfig& dcs, SimulatorOptions options,
                     tags::TagTable* table)
    : plant_(plant),
      options_(std::move(options)),
      table_(table),
      tags_(Declare(plant, table)),
      dcs_(dcs, plant, table, options_.blocks),
      integrator_(plant, options_.integrator),
      normal_(std::make_unique<Normal>(options_.seed)) {
  for (const Disturbance& d : options_.disturbances) {
    Target tg;
    if (int j = plant.FindInput(d.target); j >= 0) {
      tg = {true, j};
    } else if (int i = plant.FindState(d.target); i >= 0) {
      tg = {false, i};
    } else {
      throw std::invalid_argument("disturbance " + ToString(d) + ": '" + d.target +
                                  "' is not an input or state of plant '" + plant.name() + "'");
    }
    if (!std::isfinite(d.time) || d.time < 0 || !std::isfinite(d.amount) || !(d.duration > 0))
      throw std::invalid_argument("disturbance " + ToString(d) + ": bad time, amount or duration");
    dist_target_.push_back(tg);
  }
  applied_.assign(options_.disturbances.size(), 0);
  sigma_x_.assign(static_cast<std::size_t>(plant.num_states()), 0.0);
  sigma_y_.assign(static_cast<std::size_t>(plant.num_outputs()), 0.0);
  for (const Noise& n : options_.noise) {
    if (!(n.sigma >= 0) || !std::isfinite(n.sigma))
      throw std::invalid_argument("noise on '" + n.tag + "': sigma must be finite and >= 0");
    if (int i = plant.FindState(n.tag); i >= 0) {
      sigma_x_[static_cast<std::size_t>(i)] = n.sigma;
    } else if (int k = plant.FindOutput(n.tag); k >= 0) {
      sigma_y_[static_cast<std::size_t>(k)] = n.sigma;
    } else {
      throw std::invalid_argument("noise on '" + n.tag + "': not a state or output of plant '" +
                                  plant.name() + "'");
    }
  }
  u_ = Eigen::VectorXd::Zero(plant.num_inputs());
  x_ = Eigen::VectorXd::Zero(plant.num_states());
  y_ = Eigen::VectorXd::Zero(plant.num_outputs());
  offset_ = Eigen::VectorXd::Zero(plant.num_states());
}

Simulator::~Simulator() = default;

void Simulator::Start(double t, const Grade& grade) { Start(t, grade.x, grade.u); }

void Simulator::Start(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  if (x.size() != plant_.num_states() || u.size() != plant_.num_inputs())
    throw std::invalid_argument("simulator Start: x or u has the wrong size");
  if (!x.allFinite() || !u.allFinite() || !std::isfinite(t))
    throw std::invalid_argument("simulator Start: x, u or t is not finite");
  integrator_.Reset(t, x);
  t_ = t;
  std::fill(applied_.begin(), applied_.end(), 0);
  offset_.setZero();
  integrator_.set_offset(offset_);
  for (int j = 0; j < plant_.num_inputs(); ++j) {
    const Quantity& q = plant_.inputs()[static_cast<std::size_t>(j)];
    u_(j) = std::clamp(u(j), q.min, q.max);
    table_->Write(tags_.input[static_cast<std::size_t>(j)], u_(j), t, options_.owner);
  }
  WriteMeasurements(t, false);  // the loops' setpoints start at the exact values
  for (std::size_t k : tags_.state) table_->SetQuality(k, tags::Quality::kGood);
  for (std::size_t k : tags_.output) table_->SetQuality(k, tags::Quality::kGood);
  dcs_.Start(t, u_);
  started_ = true;
}

void Simulator::Control() {
  if (!started_) return;
  const bool executed = dcs_.AnyDue(t_);
  if (executed) dcs_.ExecuteDue(t_);
  bool all_driven = true;
  double hold = dcs_.hold_until();
  for (int j = 0; j < plant_.num_inputs(); ++j) {
    const auto sj = static_cast<std::size_t>(j);
    const int loop = dcs_.driver(j);
    double v = loop >= 0 ? dcs_.output(static_cast<std::size_t>(loop)) : table_->value(tags_.input[sj]);
    all_driven &= loop >= 0;
    for (std::size_t k = 0; k < dist_target_.size(); ++k) {
      const Disturbance& d = options_.disturbances[k];
      if (!dist_target_[k].input || dist_target_[k].index != j) continue;
      if (t_ + Eps(t_) < d.time) {
        hold = std::min(hold, d.time);  // the input changes when it starts
        continue;
      }
      if (d.kind == Disturbance::Kind::kStep) {
        v += d.amount;
      } else {
        const double run = t_ - d.time;
        v += d.amount * std::min(run, d.duration);
        if (run < d.duration) hold = 0;  // ramping: a new value every scan
      }
    }
    const Quantity& q = plant_.inputs()[sj];
    const double applied = std::clamp(v, q.min, q.max);
    // A driven input's tag is the applied value, stamped when the loop (re)computed it.
    if (loop >= 0 && (executed || applied != u_(j)))
      table_->Write(tags_.input[sj], applied, t_, options_.owner);
    u_(j) = applied;
  }
  hold_ = all_driven ? hold : 0.0;
}

double Simulator::NextStateEvent(double after) const {
  double next = kInf;
  for (std::size_t k = 0; k < dist_target_.size(); ++k) {
    if (dist_target_[k].input) continue;
    const Disturbance& d = options_.disturbances[k];
    if (d.time > after + Eps(after)) next = std::min(next, d.time);
    if (d.kind == Disturbance::Kind::kRamp && std::isfinite(d.duration) &&
        d.time + d.duration > after + Eps(after))
      next = std::min(next, d.time + d.duration);
  }
  return next;
}

SimulatorStatus Simulator::Advance(double t_next) {
  SimulatorStatus st;
  if (!started_) {
    st.ok = false;
    st.message = "simulator: Start was not called (or a failure needs a new Start)";
    return st;
  }
  if (!(t_next > t_)) {
    st.ok = false;
    st.message = "simulator: the next scan is not after the present one";
    return st;
  }
  double t = t_;
  for (;;) {
    // State disturbances due now: steps jump the state; ramps set the derivative offset.
    bool jumped = false;
    bool offset_changed = false;
    for (std::size_t k = 0; k < dist_target_.size(); ++k) {
      if (dist_target_[k].input) continue;
      const Disturbance& d = options_.disturbances[k];
      const int i = dist_target_[k].index;
      if (d.kind == Disturbance::Kind::kStep) {
        if (!applied_[k] && d.time <= t + Eps(t)) {
          if (!jumped) x_ = integrator_.state();
          x_(i) += d.amount;
          applied_[k] = 1;
          jumped = true;
        }
      }
    }
    Eigen::Index ni = offset_.size();
    for (Eigen::Index i = 0; i < ni; ++i) {
      double o = 0;
      for (std::size_t k = 0; k < dist_target_.size(); ++k) {
        const Disturbance& d = options_.disturbances[k];
        if (dist_target_[k].input || dist_target_[k].index != i || d.kind != Disturbance::Kind::kRamp)
          continue;
        if (d.time <= t + Eps(t) && t + Eps(t) < d.time + d.duration) o += d.amount;
      }
      if (o != offset_(i)) {
        offset_(i) = o;
        offset_changed = true;
      }
    }
    if (jumped) integrator_.Reset(t, x_);
    if (offset_changed) integrator_.set_offset(offset_);
    const double t_seg = std::min(t_next, NextStateEvent(t));
    const AdvanceStatus a = integrator_.AdvanceTo(t_seg, u_, hold_);
    if (!a.ok) {
      for (std::size_t k : tags_.state) table_->SetQuality(k, tags::Quality::kBad);
      for (std::size_t k : tags_.output) table_->SetQuality(k, tags::Quality::kBad);
      started_ = false;
      st.ok = false;
      st.message = a.message;
      return st;
    }
    t = t_seg;
    if (t >= t_next) break;
  }
  t_ = t_next;
  WriteMeasurements(t_next, true);
  return st;
}

void Simulator::WriteMeasurements(double t, bool noise) {
  // Every state and output is measured at every scan (stamped t); a sensor reads within its
  // range, so noisy values are clamped to the quantity's bounds. Alarms are written when they
  // change, so that their timestamps say when.
  const Eigen::VectorXd& x = integrator_.state();
  plant_.CalcOutputs(x, &y_);
  const auto& states = plant_.states();
  const auto& outputs = plant_.outputs();
  for (int i = 0; i < plant_.num_states(); ++i) {
    const auto si = static_cast<std::size_t>(i);
    double v = x(i);
    if (noise && sigma_x_[si] > 0)
      v = std::clamp(v + sigma_x_[si] * normal_->Gaussian(), states[si].min, states[si].max);
    table_->Write(tags_.state[si], v, t, options_.owner);
  }
  for (int k = 0; k < plant_.num_outputs(); ++k) {
    const auto sk = static_cast<std::size_t>(k);
    double v = y_(k);
    if (noise && sigma_y_[sk] > 0)
      v = std::clamp(v + sigma_y_[sk] * normal_->Gaussian(), outputs[sk].min, outputs[sk].max);
    table_->Write(tags_.output[sk], v, t, options_.owner);
  }
  for (const AlarmTag& a : tags_.alarms) {
    const double v = integrator_.held(a.state) == a.side ? 1 : 0;
    if (!noise || table_->value(a.tag) != v) table_->Write(a.tag, v, t, options_.owner);
  }
}

SimulatorState Simulator::Save() const {
  SimulatorState s;
  s.started = started_;
  s.time = t_;
  s.hold = hold_;
  s.inputs.assign(u_.data(), u_.data() + u_.size());
  s.offset.assign(offset_.data(), offset_.data() + offset_.size());
  s.disturbances_applied = applied_;
  s.noise_state.assign(std::begin(normal_->s), std::end(normal_->s));
  s.noise_spare = normal_->spare;
  s.noise_has_spare = normal_->has_spare;
  s.integrator = integrator_.Save();
  s.dcs = dcs_.Save();
  s.tags.reserve(table_->size());
  for (std::size_t i = 0; i < table_->size(); ++i)
    s.tags.push_back({table_->info(i).name, table_->value(i), table_->timestamp(i),
                      table_->quality(i), table_->owner(i), table_->claimant(i)});
  return s;
}

void Simulator::Restore(const SimulatorState& s) {
  auto fail = [](const std::string& why) { throw std::invalid_argument("simulator state: " + why); };
  if (s.inputs.size() != static_cast<std::size_t>(plant_.num_inputs()))
    fail(std::to_string(s.inputs.size()) + " input(s) saved, plant '" + plant_.name() + "' has " +
         std::to_string(plant_.num_inputs()));
  if (s.offset.size() != static_cast<std::size_t>(plant_.num_states()))
    fail(std::to_string(s.offset.size()) + " state offset(s) saved, plant '" + plant_.name() +
         "' has " + std::to_string(plant_.num_states()) + " states");
  if (s.disturbances_applied.size() != applied_.size())
    fail(std::to_string(s.disturbances_applied.size()) + " disturbance(s) saved, " +
         std::to_string(applied_.size()) + " configured");
  if (s.noise_state.size() != 4) fail("the noise generator needs 4 words");
  if (s.dcs.loops.size() != dcs_.num_loops())
    fail(std::to_string(s.dcs.loops.size()) + " DCS loop(s) saved, " +
         std::to_string(dcs_.num_loops()) + " configured");
  if (s.dcs.blocks.size() != dcs_.num_blocks())
    fail(std::to_string(s.dcs.blocks.size()) + " DCS block(s) saved, " +
         std::to_string(dcs_.num_blocks()) + " configured");
  for (std::size_t k = 0; k < s.dcs.blocks.size(); ++k)
    if (std::string why; !dcs_.block(k).Fits(s.dcs.blocks[k], &why))
      fail("DCS block " + dcs_.block(k).name() + ": " + why);
  if (!std::isfinite(s.time) || !std::isfinite(s.hold)) fail("time or hold is not finite");
  for (double v : s.inputs)
    if (!std::isfinite(v)) fail("an input is not finite");
  std::vector<std::size_t> index(s.tags.size());
  std::vector<std::uint8_t> seen(table_->size(), 0);
  for (std::size_t k = 0; k < s.tags.size(); ++k) {
    auto i = table_->Find(s.tags[k].name);
    if (!i) fail("tag '" + s.tags[k].name + "' is saved but not in the tag table");
    if (!std::isfinite(s.tags[k].value)) fail("tag '" + s.tags[k].name + "': the value is not finite");
    index[k] = *i;
    seen[*i] = 1;
  }
  for (std::size_t i = 0; i < table_->size(); ++i)
    if (!seen[i]) fail("tag '" + table_->info(i).name + "' of the tag table is not saved");
  integrator_.Restore(s.integrator);  // checks its own sizes before changing anything
  for (std::size_t k = 0; k < s.tags.size(); ++k) {
    const SavedTag& t = s.tags[k];
    table_->Write(index[k], t.value, t.timestamp, t.writer);
    table_->SetQuality(index[k], t.quality);
    table_->Claim(index[k], t.claimant);
  }
  dcs_.Restore(s.dcs);
  started_ = s.started;
  t_ = s.time;
  hold_ = s.hold;
  for (std::size_t j = 0; j < s.inputs.size(); ++j) u_(static_cast<Eigen::Index>(j)) = s.inputs[j];
  for (std::size_t i = 0; i < s.offset.size(); ++i)
    offset_(static_cast<Eigen::Index>(i)) = s.offset[i];
  integrator_.set_offset(offset_);
  applied_ = s.disturbances_applied;
  for (std::size_t w = 0; w < 4; ++w) normal_->s[w] = s.noise_state[w];
  normal_->spare = s.noise_spare;
  normal_->has_spare = s.noise_has_spare;
}

}  // namespace gradeflow::plants
