#include "optimizer/problem.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "base/text.h"
#include "base/file.h"

namespace gradeflow::optimizer {

const char* AlgorithmName(Algorithm a) {
  switch (a) {
    case Algorithm::kSlsqp: return "slsqp";
    case Algorithm::kAuglag: return "auglag";
    case Algorithm::kAuglagLbfgs: return "auglag-lbfgs";
    case Algorithm::kCobyla: return "cobyla";
    case Algorithm::kIsres: return "isres";
  }
  return "?";
}

bool ParseAlgorithm(const std::string& s, Algorithm* out) {
  for (Algorithm a : {Algorithm::kSlsqp, Algorithm::kAuglag, Algorithm::kAuglagLbfgs,
                      Algorithm::kCobyla, Algorithm::kIsres})
    if (s == AlgorithmName(a)) {
      *out = a;
      return true;
    }
  return false;
}

std::string ParameterizationName(const Problem& p) {
  auto name = [](const ControlSpec& c) {
    return std::string(c.order == 0 ? "pwc" : "pwl") + "-" + std::to_string(c.segments) + "-" +
           (c.times == Times::kFree ? "free" : "fixed");
  };
  if (p.controls.empty()) return name(p.default_control);
  const std::string first = name(p.controls.front());
  for (const auto& c : p.controls)
    if (name(c) != first) return first + "-mixed";
  return first;
}

bool ParseParameterization(const std::string& name, ControlSpec* spec, std::string* error) {
  const auto fail = [&] {
    *error = "\"" + name + "\" is not a parameterization: pwc-N-free, pwc-N-fixed, pwl-N-free or pwl-N-fixed (N segments, 1 to 1000)";
    return false;
  };
  const auto a = name.find('-'), b = name.rfind('-');
  if (a == std::string::npos || b == a) return fail();
  const std::string kind = name.substr(0, a), count = name.substr(a + 1, b - a - 1), times = name.substr(b + 1);
  if ((kind != "pwc" && kind != "pwl") || (times != "free" && times != "fixed")) return fail();
  if (count.empty() || count.size() > 4 || count.find_first_not_of("0123456789") != std::string::npos) return fail();
  const int n = std::stoi(count);
  if (n < 1 || n > 1000) return fail();
  spec->order = kind == "pwc" ? 0 : 1;
  spec->segments = n;
  spec->times = times == "free" ? Times::kFree : Times::kFixed;
  return true;
}

namespace {

using json = nlohmann::json;

/// Reads the fields of one JSON object, refusing unknown ones and wrong types, with the
/// field's path in every message.
class Reader {
 public:
  Reader(const json& j, std::string path, std::string* error) : j_(j), path_(std::move(path)), error_(error) {}

  bool IsObject() {
    if (j_.is_object()) return true;
    return Fail(path_.empty() ? "problem" : path_, "must be a JSON object");
  }
  bool Known(std::initializer_list<const char*> names) {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      bool ok = false;
      for (const char* n : names) ok = ok || it.key() == n;
      if (!ok) {
        std::string known;
        for (const char* n : names) known += std::string(known.empty() ? "" : ", ") + n;
        return Fail(Path(it.key()), "unknown field (known: " + known + ")");
      }
    }
    return true;
  }
  bool Has(const char* k) const { return j_.contains(k); }
  std::string Path(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }

  bool String(const char* k, std::string* out) {
    if (!Has(k)) return true;
    if (!j_[k].is_string()) return Fail(Path(k), "must be a string");
    *out = j_[k].get<std::string>();
    return true;
  }
  bool Number(const char* k, double* out) {
    if (!Has(k)) return true;
    if (!j_[k].is_number()) return Fail(Path(k), "must be a number");
    *out = j_[k].get<double>();
    if (!std::isfinite(*out)) return Fail(Path(k), "must be finite");
    return true;
  }
  bool OptNumber(const char* k, std::optional<double>* out) {
    if (!Has(k) || j_[k].is_null()) return true;
    double v = 0;
    if (!Number(k, &v)) return false;
    *out = v;
    return true;
  }
  bool Int(const char* k, int* out) {
    if (!Has(k)) return true;
    if (!j_[k].is_number_integer()) return Fail(Path(k), "must be an integer");
    const auto v = j_[k].get<long long>();
    if (v < -1000000000LL || v > 1000000000LL) return Fail(Path(k), "is out of range");
    *out = static_cast<int>(v);
    return true;
  }
  bool Bool(const char* k, bool* out) {
    if (!Has(k)) return true;
    if (!j_[k].is_boolean()) return Fail(Path(k), "must be true or false");
    *out = j_[k].get<bool>();
    return true;
  }
  bool Numbers(const char* k, std::vector<double>* out) {
    if (!Has(k)) return true;
    if (!j_[k].is_array()) return Fail(Path(k), "must be an array of numbers");
    out->clear();
    for (std::size_t i = 0; i < j_[k].size(); ++i) {
      const auto& e = j_[k][i];
      if (!e.is_number() || !std::isfinite(e.get<double>()))
        return Fail(Path(k) + "[" + std::to_string(i) + "]", "must be a finite number");
      out->push_back(e.get<double>());
    }
    return true;
  }
  bool Strings(const char* k, std::vector<std::string>* out) {
    if (!Has(k)) return true;
    if (!j_[k].is_array()) return Fail(Path(k), "must be an array of strings");
    out->clear();
    for (std::size_t i = 0; i < j_[k].size(); ++i) {
      if (!j_[k][i].is_string()) return Fail(Path(k) + "[" + std::to_string(i) + "]", "must be a string");
      out->push_back(j_[k][i].get<std::string>());
    }
    return true;
  }
  bool Fail(const std::string& field, const std::string& msg) {
    *error_ = field + ": " + msg;
    return false;
  }
  const json& j() const { return j_; }

 private:
  const json& j_;
  std::string path_;
  std::string* error_;
};

bool ReadTimes(Reader* r, const char* k, Times* out) {
  std::string s;
  if (!r->String(k, &s)) return false;
  if (!r->Has(k)) return true;
  if (s == "free") *out = Times::kFree;
  else if (s == "fixed") *out = Times::kFixed;
  else return r->Fail(r->Path(k), "must be \"free\" or \"fixed\", not \"" + s + "\"");
  return true;
}

/// order (0|1) or control ("pwc"|"pwl"), segments, times, continuous.
bool ReadControlFields(Reader* r, ControlSpec* c) {
  if (r->Has("order") && r->Has("control"))
    return r->Fail(r->Path("control"), "give either \"order\" or \"control\", not both");
  if (!r->Int("order", &c->order)) return false;
  if (r->Has("control")) {
    std::string s;
    if (!r->String("control", &s)) return false;
    if (s == "pwc") c->order = 0;
    else if (s == "pwl") c->order = 1;
    else return r->Fail(r->Path("control"), "must be \"pwc\" or \"pwl\", not \"" + s + "\"");
  }
  return r->Int("segments", &c->segments) && ReadTimes(r, "times", &c->times) &&
         r->Bool("continuous", &c->continuous) && r->OptNumber("min", &c->min) &&
         r->OptNumber("max", &c->max);
}

std::string Num(double v) { return FormatSignificant(v, 17); }

}  // namespace

bool ProblemFromJson(const json& j, Problem* out, std::string* error) {
  Problem p;
  Reader r(j, "", error);
  if (!r.IsObject() ||
      !r.Known({"plant", "config", "from", "to", "horizon", "cost", "terminal", "parameterization",
                "controls", "algorithm", "max_evaluations", "staged", "multistart", "start", "integration"}))
    return false;
  if (!r.String("plant", &p.plant) || !r.String("config", &p.config) || !r.String("from", &p.from) ||
      !r.String("to", &p.to) || !r.Number("horizon", &p.horizon) ||
      !r.Int("max_evaluations", &p.max_evaluations) || !r.Bool("staged", &p.staged))
    return false;
  if (r.Has("algorithm")) {
    std::string s;
    if (!r.String("algorithm", &s)) return false;
    if (!ParseAlgorithm(s, &p.algorithm))
      return r.Fail("algorithm", "unknown algorithm \"" + s +
                                     "\" (known: slsqp, auglag, auglag-lbfgs, cobyla, isres)");
  }
  if (r.Has("cost")) {
    Reader c(j["cost"], "cost", error);
    if (!c.IsObject() || !c.Known({"R", "Q", "scale"}) || !c.Numbers("R", &p.r) ||
        !c.Numbers("Q", &p.q) || !c.Number("scale", &p.cost_scale))
      return false;
  }
  if (r.Has("terminal")) {
    Reader t(j["terminal"], "terminal", error);
    if (!t.IsObject() || !t.Known({"states", "tolerance"}) || !t.Strings("states", &p.terminal_states) ||
        !t.Number("tolerance", &p.terminal_tolerance))
      return false;
  }
  if (r.Has("parameterization")) {
    Reader q(j["parameterization"], "parameterization", error);
    if (!q.IsObject() ||
        !q.Known({"order", "control", "segments", "times", "continuous", "min", "max", "min_segment",
                  "switching", "continuity_constraints", "u0"}) ||
        !ReadControlFields(&q, &p.default_control) || !q.Number("min_segment", &p.min_segment) ||
        !q.Bool("continuity_constraints", &p.continuity_constraints))
      return false;
    std::string s;
    if (q.Has("switching")) {
      if (!q.String("switching", &s)) return false;
      if (s == "common") p.common_times = true;
      else if (s == "per-control") p.common_times = false;
      else return q.Fail("parameterization.switching", "must be \"per-control\" or \"common\", not \"" + s + "\"");
    }
    if (q.Has("u0")) {
      if (!q.String("u0", &s)) return false;
      if (s == "fixed") p.u0_fixed = true;
      else if (s == "free") p.u0_fixed = false;
      else return q.Fail("parameterization.u0", "must be \"free\" or \"fixed\", not \"" + s + "\"");
    }
  }
  if (r.Has("controls")) {
    if (!j["controls"].is_object()) return r.Fail("controls", "must be an object keyed by input name");
    for (auto it = j["controls"].begin(); it != j["controls"].end(); ++it) {
      ControlSpec c = p.default_control;
      c.input = it.key();
      Reader cr(it.value(), "controls." + it.key(), error);
      if (!cr.IsObject() ||
          !cr.Known({"order", "control", "segments", "times", "continuous", "min", "max"}) ||
          !ReadControlFields(&cr, &c))
        return false;
      p.controls.push_back(std::move(c));
    }
  }
  if (r.Has("multistart")) {
    Reader m(j["multistart"], "multistart", error);
    if (!m.IsObject() || !m.Known({"count", "seed"}) || !m.Int("count", &p.multistart)) return false;
    if (m.Has("seed")) {
      if (!j["multistart"]["seed"].is_number_unsigned())
        return m.Fail("multistart.seed", "must be a non-negative integer");
      p.seed = j["multistart"]["seed"].get<std::uint64_t>();
    }
  }
  if (r.Has("integration")) {
    Reader m(j["integration"], "integration", error);
    if (!m.IsObject() || !m.Known({"rtol", "atol", "method", "sensitivities"}) || !m.Number("rtol", &p.rtol) ||
        !m.Number("atol", &p.atol))
      return false;
    if (m.Has("method")) {
      std::string s;
      if (!m.String("method", &s)) return false;
      if (s == "bdf") p.integrator_bdf = true;
      else if (s == "adams") p.integrator_bdf = false;
      else return m.Fail("integration.method", "must be \"adams\" or \"bdf\", not \"" + s + "\"");
    }
    if (m.Has("sensitivities")) {
      std::string s;
      if (!m.String("sensitivities", &s)) return false;
      if (s == "augmented") p.sensitivity = SensitivityMethod::kAugmented;
      else if (s == "cvodes") p.sensitivity = SensitivityMethod::kCvodes;
      else return m.Fail("integration.sensitivities", "must be \"augmented\" or \"cvodes\", not \"" + s + "\"");
    }
  }
  if (r.Has("start")) {
    if (!j["start"].is_object()) return r.Fail("start", "must be an object keyed by input name");
    for (auto it = j["start"].begin(); it != j["start"].end(); ++it) {
      ControlStart s;
      s.input = it.key();
      Reader sr(it.value(), "start." + it.key(), error);
      if (!sr.IsObject() || !sr.Known({"values", "breakpoints"}) || !sr.Numbers("values", &s.values) ||
          !sr.Numbers("breakpoints", &s.breakpoints))
        return false;
      if (!sr.Has("values")) return sr.Fail("start." + it.key() + ".values", "is required");
      p.start.push_back(std::move(s));
    }
  }
  *out = std::move(p);
  return true;
}

bool LoadProblemFile(const std::string& path, Problem* out, std::string* error) {
  std::string text;
  if (std::string why; !ReadTextFile(path, &text, &why)) {
    *error = path + ": " + why;
    return false;
  }
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    *error = path + ": not valid JSON: " + e.what();
    return false;
  }
  std::string e;
  if (!ProblemFromJson(j, out, &e)) {
    *error = path + ": " + e;
    return false;
  }
  return true;
}

namespace {

nlohmann::ordered_json ControlJson(const ControlSpec& c, bool with_bounds) {
  nlohmann::ordered_json o;
  o["order"] = c.order;
  o["segments"] = c.segments;
  o["times"] = c.times == Times::kFree ? "free" : "fixed";
  o["continuous"] = c.continuous;
  if (with_bounds) {
    o["min"] = c.min ? nlohmann::ordered_json(*c.min) : nlohmann::ordered_json(nullptr);
    o["max"] = c.max ? nlohmann::ordered_json(*c.max) : nlohmann::ordered_json(nullptr);
  }
  return o;
}

bool SameAsDefault(const ControlSpec& c, const ControlSpec& d) {
  return c.order == d.order && c.segments == d.segments && c.times == d.times &&
         c.continuous == d.continuous && c.min == d.min && c.max == d.max;
}

}  // namespace

nlohmann::ordered_json ProblemToJson(const Problem& p) {
  nlohmann::ordered_json j;
  j["plant"] = p.plant;
  j["config"] = p.config;
  j["from"] = p.from;
  j["to"] = p.to;
  j["horizon"] = p.horizon;
  j["cost"] = {{"R", p.r}, {"Q", p.q}, {"scale", p.cost_scale}};
  j["terminal"] = {{"states", p.terminal_states}, {"tolerance", p.terminal_tolerance}};
  auto par = ControlJson(p.default_control, true);
  par["min_segment"] = p.min_segment;
  par["switching"] = p.common_times ? "common" : "per-control";
  par["continuity_constraints"] = p.continuity_constraints;
  par["u0"] = p.u0_fixed ? "fixed" : "free";
  j["parameterization"] = par;
  // Controls equal to the default are left out, so a resolved and an unresolved problem have
  // the same canonical form (and hash).
  nlohmann::ordered_json controls = nlohmann::ordered_json::object();
  for (const auto& c : p.controls)
    if (!SameAsDefault(c, p.default_control)) controls[c.input] = ControlJson(c, true);
  j["controls"] = controls;
  j["algorithm"] = AlgorithmName(p.algorithm);
  j["max_evaluations"] = p.max_evaluations;
  j["staged"] = p.staged;
  j["multistart"] = {{"count", p.multistart}, {"seed", p.seed}};
  nlohmann::ordered_json start = nlohmann::ordered_json::object();
  for (const auto& s : p.start) start[s.input] = {{"values", s.values}, {"breakpoints", s.breakpoints}};
  j["start"] = start;
  j["integration"] = {{"rtol", p.rtol}, {"atol", p.atol}, {"method", p.integrator_bdf ? "bdf" : "adams"},
                        {"sensitivities", p.sensitivity == SensitivityMethod::kCvodes ? "cvodes" : "augmented"}};
  return j;
}

std::string ProblemHash(const Problem& p) {
  const std::string text = ProblemToJson(p).dump();
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

bool ResolveControls(const plants::Plant& plant, Problem* p, std::string* error) {
  std::vector<ControlSpec> out;
  std::set<std::string> seen;
  for (const auto& c : p->controls) {
    if (plant.FindInput(c.input) < 0) {
      std::string known;
      for (const auto& q : plant.inputs()) known += (known.empty() ? "" : ", ") + q.name;
      *error = "controls." + c.input + ": unknown input of plant " + plant.name() + " (known: " + known + ")";
      return false;
    }
    if (!seen.insert(c.input).second) {
      *error = "controls." + c.input + ": given twice";
      return false;
    }
  }
  for (const auto& q : plant.inputs()) {
    ControlSpec c = p->default_control;
    for (const auto& given : p->controls)
      if (given.input == q.name) c = given;
    c.input = q.name;
    out.push_back(c);
  }
  p->controls = std::move(out);
  return true;
}

namespace {

bool CheckControl(const std::string& where, const ControlSpec& c, const plants::Quantity& q,
                  std::string* error) {
  if (c.order != 0 && c.order != 1) {
    *error = where + ".order: must be 0 (steps) or 1 (ramps), not " + std::to_string(c.order);
    return false;
  }
  if (c.segments < 1 || c.segments > 1000) {
    *error = where + ".segments: must be between 1 and 1000, not " + std::to_string(c.segments);
    return false;
  }
  const double lo = c.min.value_or(q.min), hi = c.max.value_or(q.max);
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    *error = where + ": input " + q.name + " needs finite bounds (min and max)";
    return false;
  }
  if (!(lo < hi)) {
    *error = where + ".min: must be below max (" + Num(lo) + " >= " + Num(hi) + ")";
    return false;
  }
  return true;
}

}  // namespace

bool CheckProblem(const plants::Plant& plant, const Problem& p, std::string* error) {
  auto fail = [&](const std::string& m) {
    *error = m;
    return false;
  };
  if (p.plant != plant.name()) return fail("plant: the problem names \"" + p.plant + "\" but the plant is " + plant.name());
  auto grade = [&](const std::string& field, const std::string& g) {
    if (g.empty()) return fail(field + ": missing (a grade of " + plant.name() + ")");
    for (const auto& s : plant.grade_specs())
      if (s.name == g) return true;
    std::string known;
    for (const auto& s : plant.grade_specs()) known += (known.empty() ? "" : ", ") + s.name;
    return fail(field + ": unknown grade \"" + g + "\" of plant " + plant.name() + " configuration " +
                plant.config() + " (known: " + known + ")");
  };
  if (!grade("from", p.from) || !grade("to", p.to)) return false;
  if (!(p.horizon > 0) || !std::isfinite(p.horizon))
    return fail("horizon: must be a positive number of seconds, not " + Num(p.horizon));
  const int n = plant.num_states(), m = plant.num_inputs();
  if (!p.r.empty() && static_cast<int>(p.r.size()) != m)
    return fail("cost.R: needs one weight per input (" + std::to_string(m) + "), has " + std::to_string(p.r.size()));
  for (double w : p.r)
    if (w < 0) return fail("cost.R: weights must be >= 0");
  if (!p.q.empty() && static_cast<int>(p.q.size()) != n)
    return fail("cost.Q: needs one weight per state (" + std::to_string(n) + "), has " + std::to_string(p.q.size()));
  for (double w : p.q)
    if (w < 0) return fail("cost.Q: weights must be >= 0");
  if (!(p.cost_scale > 0)) return fail("cost.scale: must be > 0");
  std::set<std::string> seen;
  for (const auto& s : p.terminal_states) {
    if (plant.FindState(s) < 0) return fail("terminal.states: unknown state \"" + s + "\" of plant " + plant.name());
    if (!seen.insert(s).second) return fail("terminal.states: \"" + s + "\" given twice");
  }
  if (!(p.terminal_tolerance > 0)) return fail("terminal.tolerance: must be > 0");
  if (!(p.min_segment >= 0)) return fail("parameterization.min_segment: must be >= 0");
  if (static_cast<int>(p.controls.size()) != m)
    return fail("controls: one per input expected (call ResolveControls)");
  int common_segments = -1;
  for (int j = 0; j < m; ++j) {
    const auto& c = p.controls[j];
    const auto& q = plant.inputs()[j];
    if (c.input != q.name) return fail("controls: out of input order at " + c.input);
    if (!CheckControl("controls." + c.input, c, q, error)) return false;
    if (c.times == Times::kFree && c.segments * p.min_segment > p.horizon)
      return fail("controls." + c.input + ": " + std::to_string(c.segments) + " segments of at least " +
                  Num(p.min_segment) + " s (parameterization.min_segment) do not fit in the horizon " +
                  Num(p.horizon) + " s");
    if (p.common_times && c.times == Times::kFree) {
      if (common_segments >= 0 && c.segments != common_segments)
        return fail("parameterization.switching: common switching times need the same number of free segments for every control");
      common_segments = c.segments;
    }
  }
  if (p.common_times)
    for (const auto& c : p.controls)
      if (c.times != Times::kFree)
        return fail("parameterization.switching: common switching times need free times for every control (controls." + c.input + ".times is fixed)");
  if (p.algorithm == Algorithm::kIsres && p.max_evaluations < 100)
    return fail("max_evaluations: isres needs at least 100");
  if (p.max_evaluations < 1) return fail("max_evaluations: must be >= 1");
  if (p.multistart < 0 || p.multistart > 10000) return fail("multistart.count: must be between 0 and 10000");
  if (!(p.rtol > 0 && p.rtol < 1e-2)) return fail("integration.rtol: must be in (0, 1e-2)");
  if (!(p.atol > 0)) return fail("integration.atol: must be > 0");
  std::set<std::string> started;
  for (const auto& s : p.start) {
    const int j = plant.FindInput(s.input);
    const std::string where = "start." + s.input;
    if (j < 0) return fail(where + ": unknown input of plant " + plant.name());
    if (!started.insert(s.input).second) return fail(where + ": given twice");
    const auto& c = p.controls[j];
    const std::size_t nv = c.order == 0 ? static_cast<std::size_t>(c.segments)
                           : c.continuous ? static_cast<std::size_t>(c.segments + 1)
                                          : static_cast<std::size_t>(2 * c.segments);
    if (s.values.size() != nv)
      return fail(where + ".values: needs " + std::to_string(nv) + " values, has " + std::to_string(s.values.size()));
    if (!s.breakpoints.empty()) {
      if (s.breakpoints.size() != static_cast<std::size_t>(c.segments + 1))
        return fail(where + ".breakpoints: needs " + std::to_string(c.segments + 1) + " (0 ... horizon), has " +
                    std::to_string(s.breakpoints.size()));
      if (std::abs(s.breakpoints.front()) > 1e-9 || std::abs(s.breakpoints.back() - p.horizon) > 1e-9 * p.horizon)
        return fail(where + ".breakpoints: must start at 0 and end at the horizon");
      for (std::size_t k = 1; k < s.breakpoints.size(); ++k)
        if (!(s.breakpoints[k] > s.breakpoints[k - 1]))
          return fail(where + ".breakpoints: must increase");
      if (c.times == Times::kFixed)
        for (std::size_t k = 0; k < s.breakpoints.size(); ++k)
          if (std::abs(s.breakpoints[k] - p.horizon * static_cast<double>(k) / c.segments) > 1e-9 * p.horizon)
            return fail(where + ".breakpoints: the times of this control are fixed (equal segments)");
    }
  }
  return true;
}

}  // namespace gradeflow::optimizer
