#include "plants/dcs.h"

#include "base/text.h"
#include "base/file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace gradeflow::plants {

namespace internal {
// Generated at build time from plants/config/*.json (plants/config/embed.cmake).
struct BuiltinDcsConfigEntry {
  const char* name;
  const char* json;
};
extern const BuiltinDcsConfigEntry kBuiltinDcsConfigs[];
extern const std::size_t kNumBuiltinDcsConfigs;
}  // namespace internal

namespace {


using Json = nlohmann::json;

// Reads the members of one JSON object, reporting wrong types and unknown keys ("_..." keys are
// notes and ignored).
class Reader {
 public:
  Reader(const Json& obj, std::string where, std::vector<std::string>* errors)
      : obj_(obj), where_(std::move(where)), errors_(errors) {}

  void String(const char* key, std::string* out, bool required = false) {
    seen_.push_back(key);
    auto it = obj_.find(key);
    if (it == obj_.end()) {
      if (required) Error(std::string("missing \"") + key + "\"");
      return;
    }
    if (!it->is_string()) return Error(std::string("\"") + key + "\" must be a string");
    *out = it->get<std::string>();
  }
  void Number(const char* key, double* out) {
    seen_.push_back(key);
    auto it = obj_.find(key);
    if (it == obj_.end()) return;
    if (!it->is_number()) return Error(std::string("\"") + key + "\" must be a number");
    *out = it->get<double>();
    if (!std::isfinite(*out)) Error(std::string("\"") + key + "\" must be finite");
  }
  void Long(const char* key, long* out) {
    double v = static_cast<double>(*out);
    Number(key, &v);
    if (v != std::floor(v)) return Error(std::string("\"") + key + "\" must be an integer");
    *out = static_cast<long>(v);
  }
  bool Has(const char* key) const { return obj_.contains(key); }
  void Accept(const char* key) { seen_.push_back(key); }
  void Finish() {
    for (auto it = obj_.begin(); it != obj_.end(); ++it) {
      if (!it.key().empty() && it.key()[0] == '_') continue;
      if (std::find(seen_.begin(), seen_.end(), it.key()) == seen_.end())
        Error("unknown key \"" + it.key() + "\"");
    }
  }
  void Error(const std::string& m) { errors_->push_back(where_ + ": " + m); }

 private:
  const Json& obj_;
  std::string where_;
  std::vector<std::string>* errors_;
  std::vector<std::string> seen_;
};

std::string BaseName(const std::string& path) {
  std::string b = path.substr(path.find_last_of('/') + 1);
  if (b.size() > 5 && b.compare(b.size() - 5, 5, ".json") == 0) b.resize(b.size() - 5);
  return b;
}

}  // namespace

const char* LoopModeName(LoopMode m) { return m == LoopMode::kAuto ? "auto" : "manual"; }

std::optional<LoopMode> ParseLoopMode(std::string_view s) {
  if (s == "auto") return LoopMode::kAuto;
  if (s == "manual") return LoopMode::kManual;
  return std::nullopt;
}

bool ParseDcsConfig(std::string_view text, const std::string& file, DcsConfig* out,
                    std::vector<std::string>* errors) {
  const std::size_t before = errors->size();
  Json j;
  try {
    j = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    errors->push_back(file + ": invalid JSON: " + e.what());
    return false;
  }
  if (!j.is_object()) {
    errors->push_back(file + ": the configuration must be a JSON object");
    return false;
  }
  DcsConfig c;
  c.name = out->name.empty() ? BaseName(file) : out->name;
  Reader r(j, file, errors);
  r.String("name", &c.name);
  r.String("description", &c.description);
  r.String("plant", &c.plant, true);
  r.String("plant_config", &c.plant_config);
  r.String("tuned_at", &c.tuned_at);
  r.Number("period", &c.period);
  if (c.period < 0) r.Error("\"period\" must be >= 0 (0: every base scan)");

  r.Accept("integrator");
  if (auto it = j.find("integrator"); it != j.end()) {
    if (!it->is_object()) {
      r.Error("\"integrator\" must be an object");
    } else {
      Reader ri(*it, file + ": integrator", errors);
      ri.Number("rtol", &c.integrator.rtol);
      ri.Number("atol", &c.integrator.atol);
      ri.Long("max_steps", &c.integrator.max_steps);
      ri.Number("max_step", &c.integrator.max_step);
      ri.Number("jump_threshold", &c.integrator.jump_threshold);
      std::string policy;
      ri.String("input_change", &policy);
      if (policy == "reinit") {
        c.integrator.input_change = IntegratorOptions::InputChange::kReinit;
      } else if (policy == "reinit-on-jump") {
        c.integrator.input_change = IntegratorOptions::InputChange::kReinitOnJump;
      } else if (!policy.empty()) {
        ri.Error("\"input_change\" must be \"reinit\" or \"reinit-on-jump\"");
      }
      ri.Finish();
      std::string why;
      if (!c.integrator.IsValid(&why)) ri.Error(why);
    }
  }

  r.Accept("loops");
  auto loops = j.find("loops");
  if (loops == j.end() || !loops->is_array()) {
    r.Error("\"loops\" must be an array (it may be empty)");
  } else {
    for (std::size_t k = 0; k < loops->size(); ++k) {
      const Json& lj = (*loops)[k];
      const std::string where = file + ": loops[" + std::to_string(k) + "]";
      if (!lj.is_object()) {
        errors->push_back(where + ": a loop must be an object");
        continue;
      }
      LoopConfig l;
      Reader rl(lj, where, errors);
      rl.String("name", &l.name, true);
      rl.String("description", &l.description);
      rl.String("pv", &l.pv, true);
      rl.String("output", &l.output, true);
      rl.Number("kp", &l.kp);
      rl.Number("ti", &l.ti);
      rl.Number("td", &l.td);
      rl.Number("n", &l.n);
      rl.Number("tt", &l.tt);
      rl.Number("b", &l.b);
      rl.Number("out_min", &l.out_min);
      rl.Number("out_max", &l.out_max);
      rl.Number("deviation_alarm", &l.deviation_alarm);
      std::string mode;
      rl.String("mode", &mode);
      if (!mode.empty()) {
        if (auto m = ParseLoopMode(mode)) {
          l.mode = *m;
        } else {
          rl.Error("\"mode\" must be \"auto\" or \"manual\"");
        }
      }
      rl.Finish();
      c.loops.push_back(std::move(l));
    }
  }
  // Controller blocks beside the loops: kept as JSON, read by the part that runs them.
  r.Accept("mpc");
  if (auto blocks = j.find("mpc"); blocks != j.end()) {
    if (!blocks->is_array()) {
      r.Error("\"mpc\" must be an array of MPC blocks");
    } else {
      for (std::size_t k = 0; k < blocks->size(); ++k) {
        const Json& bj = (*blocks)[k];
        DcsBlockConfig b;
        b.type = "mpc";
        b.where = file + ": mpc[" + std::to_string(k) + "]";
        if (!bj.is_object()) {
          errors->push_back(b.where + ": an MPC block must be an object");
          continue;
        }
        auto n = bj.find("name");
        if (n == bj.end() || !n->is_string()) {
          errors->push_back(b.where + ": missing \"name\" (a string: the block's tag prefix)");
          continue;
        }
        b.name = n->get<std::string>();
        b.json = bj.dump();
        c.blocks.push_back(std::move(b));
      }
    }
  }
  r.Finish();
  if (errors->size() != before) return false;
  *out = std::move(c);
  return true;
}

bool LoadDcsConfig(const std::string& path, DcsConfig* out, std::vector<std::string>* errors) {
  std::string text;
  if (std::string why; !ReadTextFile(path, &text, &why)) {
    errors->push_back(path + ": " + why);
    return false;
  }
  out->name = BaseName(path);
  return ParseDcsConfig(text, path, out, errors);
}

std::optional<std::string_view> BuiltinDcsConfig(std::string_view name) {
  for (std::size_t i = 0; i < internal::kNumBuiltinDcsConfigs; ++i)
    if (name == internal::kBuiltinDcsConfigs[i].name) return internal::kBuiltinDcsConfigs[i].json;
  return std::nullopt;
}

std::vector<std::string> BuiltinDcsConfigNames() {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < internal::kNumBuiltinDcsConfigs; ++i)
    names.emplace_back(internal::kBuiltinDcsConfigs[i].name);
  return names;
}

bool FindDcsConfig(const std::string& name_or_path, DcsConfig* out,
                   std::vector<std::string>* errors) {
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               (name_or_path.size() > 5 &&
                                name_or_path.compare(name_or_path.size() - 5, 5, ".json") == 0);
  if (!looks_like_path) {
    if (auto text = BuiltinDcsConfig(name_or_path)) {
      out->name = name_or_path;
      return ParseDcsConfig(*text, "plants/config/" + name_or_path + ".json", out, errors);
    }
    std::error_code ec;  // a probe that opens nothing (opening a FIFO would wait for a writer)
    if (!std::filesystem::exists(name_or_path, ec)) {
      std::string known;
      for (const auto& n : BuiltinDcsConfigNames()) known += (known.empty() ? "" : ", ") + n;
      errors->push_back("unknown DCS configuration '" + name_or_path + "' (built in: " +
                        (known.empty() ? "none" : known) + "; or give a .json file)");
      return false;
    }
  }
  return LoadDcsConfig(name_or_path, out, errors);
}

bool CheckDcsConfig(const DcsConfig& c, const Plant& plant, std::vector<std::string>* errors) {
  const std::size_t before = errors->size();
  const std::string where = "DCS configuration '" + c.name + "'";
  if (!c.plant.empty() && c.plant != plant.name())
    errors->push_back(where + " is for plant '" + c.plant + "', not '" + plant.name() + "'");
  if (!(c.period >= 0) || !std::isfinite(c.period))
    errors->push_back(where + ": period must be >= 0");
  std::string why;
  if (!c.integrator.IsValid(&why)) errors->push_back(where + ": integrator: " + why);
  std::vector<std::string> names;
  std::vector<int> driven(static_cast<std::size_t>(plant.num_inputs()), -1);
  for (std::size_t k = 0; k < c.loops.size(); ++k) {
    const LoopConfig& l = c.loops[k];
    const std::string lw = where + ": loop '" + l.name + "'";
    if (!IsIdentifier(l.name)) errors->push_back(lw + ": the name must be an identifier (a tag prefix)");
    if (std::find(names.begin(), names.end(), l.name) != names.end())
      errors->push_back(lw + ": duplicate loop name");
    names.push_back(l.name);
    if (plant.FindState(l.pv) < 0 && plant.FindOutput(l.pv) < 0)
      errors->push_back(lw + ": pv '" + l.pv + "' is not a state or output of plant '" + plant.name() + "'");
    const int j = plant.FindInput(l.output);
    if (j < 0) {
      errors->push_back(lw + ": output '" + l.output + "' is not an input of plant '" + plant.name() + "'");
    } else if (driven[static_cast<std::size_t>(j)] >= 0) {
      errors->push_back(lw + ": input '" + l.output + "' is already driven by loop '" +
                        c.loops[static_cast<std::size_t>(driven[static_cast<std::size_t>(j)])].name + "'");
    } else {
      driven[static_cast<std::size_t>(j)] = static_cast<int>(k);
      const auto& q = plant.inputs()[static_cast<std::size_t>(j)];
      const double lo = std::isnan(l.out_min) ? q.min : l.out_min;
      const double hi = std::isnan(l.out_max) ? q.max : l.out_max;
      if (!(lo <= hi)) errors->push_back(lw + ": out_min > out_max");
      if (lo < q.min || hi > q.max)
        errors->push_back(lw + ": the output limits lie outside the range of '" + l.output + "'");
    }
    for (auto [v, n] : {std::pair{l.kp, "kp"}, {l.ti, "ti"}, {l.td, "td"}, {l.n, "n"}, {l.tt, "tt"}, {l.b, "b"}})
      if (!std::isfinite(v)) errors->push_back(lw + ": " + n + " must be finite");
    if (l.ti < 0 || l.td < 0 || l.tt < 0) errors->push_back(lw + ": ti, td and tt must be >= 0");
    if (l.td > 0 && !(l.n > 0)) errors->push_back(lw + ": n must be > 0 with derivative action");
    if (!(l.deviation_alarm > 0)) errors->push_back(lw + ": deviation_alarm must be > 0");
  }
  for (const DcsBlockConfig& b : c.blocks) {
    if (!IsIdentifier(b.name))
      errors->push_back(b.where + ": the name '" + b.name + "' must be an identifier (a tag prefix)");
    if (std::find(names.begin(), names.end(), b.name) != names.end())
      errors->push_back(b.where + ": the name '" + b.name + "' is already a loop's or a block's");
    names.push_back(b.name);
  }
  return errors->size() == before;
}

PidOutputs PidStep(const LoopConfig& c, double lo, double hi, const PidInputs& in, PidState* s) {
  const double h = s->started ? in.h : 0.0;
  const double p = c.kp * (c.b * in.sp - in.pv);
  double d = 0;
  if (c.td > 0 && s->started && h > 0) {
    const double a = c.td / (c.td + c.n * h);
    d = a * s->derivative - c.kp * c.n * a * (in.pv - s->pv_prev);
  }
  PidOutputs o;
  if (in.mode == LoopMode::kAuto) {
    const double v = in.ff + p + s->integral + d;
    o.unlimited = v;
    o.out = std::clamp(v, lo, hi);
    if (c.ti > 0) {
      const double tt = c.tt > 0 ? c.tt : (c.td > 0 ? std::sqrt(c.ti * c.td) : c.ti);
      s->integral += c.kp * h / c.ti * (in.sp - in.pv) + h / tt * (o.out - v);
    }
  } else {
    o.out = std::clamp(in.manual_out, lo, hi);
    o.unlimited = in.manual_out;
    s->integral = o.out - (in.ff + p + d);  // tracking: the return to auto is bumpless
  }
  o.saturated = o.out <= lo || o.out >= hi;
  s->derivative = d;
  s->pv_prev = in.pv;
  s->started = true;
  return o;
}

Dcs::Dcs(const DcsConfig& config, const Plant& plant, tags::TagTable* table,
         const DcsBlockFactory& blocks)
    : config_(config), table_(table) {
  if (!config_.blocks.empty() && !blocks)
    throw std::invalid_argument("DCS configuration '" + config_.name + "' has a " +
                                config_.blocks.front().type + " block ('" +
                                config_.blocks.front().name +
                                "'), which this command cannot run (only the PI loops)");
  std::vector<std::string> errors;
  CheckDcsConfig(config_, plant, &errors);
  if (!errors.empty()) {
    std::string m;
    for (const auto& e : errors) m += (m.empty() ? "" : "; ") + e;
    throw std::invalid_argument(m);
  }
  driver_.assign(static_cast<std::size_t>(plant.num_inputs()), -1);
  const std::size_t n = config_.loops.size();
  tags_.resize(n);
  state_.assign(n, {});
  out_.assign(n, 0);
  lo_.assign(n, 0);
  hi_.assign(n, 0);
  input_.assign(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    const LoopConfig& l = config_.loops[k];
    const int j = plant.FindInput(l.output);
    input_[k] = j;
    driver_[static_cast<std::size_t>(j)] = static_cast<int>(k);
    const Quantity& uq = plant.inputs()[static_cast<std::size_t>(j)];
    lo_[k] = std::isnan(l.out_min) ? uq.min : l.out_min;
    hi_[k] = std::isnan(l.out_max) ? uq.max : l.out_max;
    const int si = plant.FindState(l.pv);
    const Quantity& pq = si >= 0 ? plant.states()[static_cast<std::size_t>(si)]
                                 : plant.outputs()[static_cast<std::size_t>(plant.FindOutput(l.pv))];
    auto measured = table_->Find(l.pv);
    if (!measured)
      throw std::invalid_argument("DCS loop '" + l.name + "': the tag '" + l.pv +
                                  "' it measures is not in the tag table");
    LoopTags& t = tags_[k];
    t.measured = *measured;
    auto opt = [](double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; };
    const std::string what = l.description.empty() ? l.name : l.name + " (" + l.description + ")";
    t.sp = table_->Declare({l.name + ".sp", ValueType::kReal, pq.unit,
                            "setpoint of " + what, opt(pq.min), opt(pq.max), 0});
    t.pv = table_->Declare({l.name + ".pv", ValueType::kReal, pq.unit,
                            "measured value of " + what + ": " + l.pv, opt(pq.min), opt(pq.max), 0});
    table_->SetReadOnly(t.pv, "is " + l.name + "'s measurement of " + l.pv);
    t.ff = table_->Declare({l.name + ".ff", ValueType::kReal, uq.unit,
                            "feedforward of " + what + " (the output at zero error)", opt(lo_[k]),
                            opt(hi_[k]), 0, l.output});
    t.out = table_->Declare({l.name + ".out", ValueType::kReal, uq.unit,
                             "output of " + what + " to " + l.output +
                                 " (written by the operator in manual mode)",
                             opt(lo_[k]), opt(hi_[k]), 0, l.output});
    t.mode = table_->Declare({l.name + ".mode", ValueType::kInt, "",
                              "mode of " + l.name + ": 0 manual, 1 auto", 0.0, 1.0,
                              static_cast<double>(l.mode)});
    t.alarm = table_->Declare({l.name + ".alarm", ValueType::kBool, "",
                               "deviation alarm of " + l.name + ": |sp - pv| above its limit", {},
                               {}, 0});
    table_->SetReadOnly(t.alarm, "is raised by " + l.name);
    // The input the loop drives is the loop's output from now on.
    if (auto in = table_->Find(l.output))
      table_->SetReadOnly(*in, "is driven by loop " + l.name + " (write " + l.name + ".ff, or " +
                                   l.name + ".out with the loop in manual)");
    t.out_lock = "is computed by " + l.name + " in auto; set " + l.name +
                 ".mode = 0 (manual) to write it";
  }
  for (const DcsBlockConfig& bc : config_.blocks) {
    std::unique_ptr<DcsBlock> b = blocks(bc, plant, table_);
    if (!b) throw std::invalid_argument(bc.where + ": a block of type '" + bc.type + "' cannot be made");
    const std::size_t bk = blocks_.size();
    const auto& driven = b->driven_inputs();
    for (std::size_t i = 0; i < driven.size(); ++i) {
      const int j = driven[i];
      if (j < 0 || j >= plant.num_inputs())
        throw std::invalid_argument(bc.where + ": drives an input the plant does not have");
      const auto sj = static_cast<std::size_t>(j);
      if (driver_[sj] >= 0)
        throw std::invalid_argument(bc.where + ": input '" + plant.inputs()[sj].name +
                                    "' is already driven by loop or block " + driver_name(j));
      driver_[sj] = static_cast<int>(n + block_outputs_.size());
      block_outputs_.emplace_back(bk, i);
    }
    blocks_.push_back(std::move(b));
  }
}

double Dcs::output(std::size_t driver) const {
  const std::size_t n = config_.loops.size();
  if (driver < n) return out_[driver];
  const auto& [b, i] = block_outputs_[driver - n];
  return blocks_[b]->output(i);
}

std::string Dcs::driver_name(int input) const {
  const int d = driver_[static_cast<std::size_t>(input)];
  if (d < 0) return "";
  const std::size_t n = config_.loops.size();
  if (static_cast<std::size_t>(d) < n) return config_.loops[static_cast<std::size_t>(d)].name;
  return blocks_[block_outputs_[static_cast<std::size_t>(d) - n].first]->name();
}

bool Dcs::AnyDue(double t) const {
  if (!started_) return false;
  if (!config_.loops.empty() && Due(t)) return true;
  for (const auto& b : blocks_)
    if (b->Due(t)) return true;
  return false;
}

void Dcs::ExecuteDue(double t) {
  if (!started_) return;
  if (!config_.loops.empty() && Due(t)) Execute(t);
  for (const auto& b : blocks_)
    if (b->Due(t)) b->Execute(t);
}

double Dcs::hold_until() const {
  double until = std::numeric_limits<double>::infinity();
  if (!config_.loops.empty()) {
    if (config_.period <= 0) return 0;
    until = next_due_;
  }
  for (const auto& b : blocks_) until = std::min(until, b->next_due());
  return std::isfinite(until) ? until : 0.0;
}

void Dcs::UpdateOutputLock(std::size_t k, LoopMode mode) {
  const LoopTags& lt = tags_[k];
  const bool locked = !table_->locked_by(lt.out).empty();
  if (mode == LoopMode::kAuto && !locked)
    table_->Lock(lt.out, kOwner, lt.out_lock);
  else if (mode != LoopMode::kAuto && locked)
    table_->Unlock(lt.out);
}

void Dcs::Start(double t, const Eigen::VectorXd& inputs) {
  for (std::size_t k = 0; k < tags_.size(); ++k) {
    const LoopTags& lt = tags_[k];
    const double pv = table_->value(lt.measured);
    const double u = std::clamp(inputs(input_[k]), lo_[k], hi_[k]);
    table_->Write(lt.sp, pv, t, kOwner);
    table_->Write(lt.pv, pv, t, kOwner);
    table_->Write(lt.ff, u, t, kOwner);
    table_->Write(lt.out, u, t, kOwner);
    table_->Write(lt.mode, static_cast<double>(config_.loops[k].mode), t, kOwner);
    table_->Write(lt.alarm, 0, t, kOwner);
    UpdateOutputLock(k, config_.loops[k].mode);
    state_[k] = {};
    out_[k] = u;
  }
  last_ = t;
  start_ = t;
  count_ = 0;
  next_due_ = t;
  started_ = true;
  for (const auto& b : blocks_) b->Start(t, inputs);
}

bool Dcs::Due(double t) const {
  if (!started_) return false;
  if (config_.period <= 0) return true;
  // Due at the first scan at or after the due time (a tolerance for the scan clock's rounding).
  return t >= next_due_ - 1e-9 * std::max(1.0, std::abs(t));
}

void Dcs::Execute(double t) {
  const double h = t - last_;
  for (std::size_t k = 0; k < tags_.size(); ++k) {
    const LoopTags& lt = tags_[k];
    const LoopConfig& c = config_.loops[k];
    PidInputs in;
    in.sp = table_->value(lt.sp);
    in.pv = table_->value(lt.measured);
    in.ff = table_->value(lt.ff);
    in.manual_out = table_->value(lt.out);
    in.mode = table_->value(lt.mode) >= 0.5 ? LoopMode::kAuto : LoopMode::kManual;
    in.h = h;
    UpdateOutputLock(k, in.mode);
    const PidOutputs o = PidStep(c, lo_[k], hi_[k], in, &state_[k]);
    out_[k] = o.out;
    table_->Write(lt.pv, in.pv, t, kOwner);
    if (in.mode == LoopMode::kAuto || o.out != in.manual_out) table_->Write(lt.out, o.out, t, kOwner);
    const double alarm = std::abs(in.sp - in.pv) > c.deviation_alarm ? 1 : 0;
    if (table_->value(lt.alarm) != alarm) table_->Write(lt.alarm, alarm, t, kOwner);
  }
  last_ = t;
  if (config_.period > 0) {
    // Due times are start + k·period (counted, so that they do not drift by rounding).
    const double eps = 1e-9 * std::max(1.0, std::abs(t));
    while (start_ + static_cast<double>(count_) * config_.period <= t + eps) ++count_;
    next_due_ = start_ + static_cast<double>(count_) * config_.period;
  } else {
    next_due_ = t;
  }
}

DcsState Dcs::Save() const {
  DcsState s;
  s.started = started_;
  s.last = last_;
  s.start = start_;
  s.count = count_;
  s.next_due = next_due_;
  s.loops = state_;
  s.out = out_;
  for (const auto& b : blocks_) s.blocks.push_back(b->Save());
  return s;
}

void Dcs::Restore(const DcsState& s) {
  const std::size_t n = config_.loops.size();
  if (s.loops.size() != n || s.out.size() != n)
    throw std::invalid_argument("DCS state: " + std::to_string(s.loops.size()) +
                                " loop(s) saved, the configuration '" + config_.name + "' has " +
                                std::to_string(n));
  for (std::size_t k = 0; k < n; ++k) {
    const PidState& p = s.loops[k];
    if (!std::isfinite(p.integral) || !std::isfinite(p.derivative) || !std::isfinite(p.pv_prev) ||
        !std::isfinite(s.out[k]))
      throw std::invalid_argument("DCS state: loop " + config_.loops[k].name +
                                  ": a value is not finite");
  }
  if (!std::isfinite(s.last) || !std::isfinite(s.start) || !std::isfinite(s.next_due) || s.count < 0)
    throw std::invalid_argument("DCS state: bad execution times");
  if (s.blocks.size() != blocks_.size())
    throw std::invalid_argument("DCS state: " + std::to_string(s.blocks.size()) +
                                " block(s) saved, the configuration '" + config_.name + "' has " +
                                std::to_string(blocks_.size()));
  // Blocks first: each checks its own state, and a block that refuses leaves the loops as
  // they were (the blocks restored before it are restored again from their saved state).
  std::vector<std::string> before;
  for (const auto& b : blocks_) before.push_back(b->Save());
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    try {
      blocks_[k]->Restore(s.blocks[k]);
    } catch (const std::invalid_argument& e) {
      for (std::size_t i = 0; i < k; ++i) blocks_[i]->Restore(before[i]);
      throw std::invalid_argument("DCS state: block " + blocks_[k]->name() + ": " + e.what());
    }
  }
  started_ = s.started;
  last_ = s.last;
  start_ = s.start;
  count_ = s.count;
  next_due_ = s.next_due;
  state_ = s.loops;
  out_ = s.out;
  for (std::size_t k = 0; k < n; ++k)
    UpdateOutputLock(k, table_->value(tags_[k].mode) >= 0.5 ? LoopMode::kAuto : LoopMode::kManual);
}

}  // namespace gradeflow::plants
