#include "mpc/config.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "base/file.h"
#include "plants/registry.h"

namespace gradeflow::mpc {

namespace {

using json = nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// One JSON object's fields, with its path for messages; every message throws.
class Fields {
 public:
  /// `top`: the file's own object (its fields read "FILE: field"; nested ones "FILE: a.b").
  Fields(const json& j, std::string path, bool top = false) : j_(j), path_(std::move(path)), top_(top) {
    if (!j_.is_object()) Fail("", "must be a JSON object");
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& why) const {
    throw std::invalid_argument(At(key) + ": " + why);
  }
  std::string At(const std::string& key) const {
    return key.empty() ? path_ : path_.empty() ? key : path_ + (top_ ? ": " : ".") + key;
  }
  void Known(std::initializer_list<const char*> names) const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      bool ok = false;
      for (const char* n : names) ok = ok || it.key() == n;
      if (ok) continue;
      std::string known;
      for (const char* n : names) known += std::string(known.empty() ? "" : ", ") + n;
      Fail(it.key(), "unknown field (known: " + known + ")");
    }
  }
  bool Has(const char* k) const { return j_.contains(k) && !j_[k].is_null(); }
  const json& operator[](const char* k) const { return j_[k]; }
  std::string String(const char* k, std::string def = "") const {
    if (!Has(k)) return def;
    if (!j_[k].is_string()) Fail(k, "must be a string");
    return j_[k].get<std::string>();
  }
  double Number(const char* k, double def) const {
    if (!Has(k)) return def;
    if (!j_[k].is_number() || !std::isfinite(j_[k].get<double>())) Fail(k, "must be a finite number");
    return j_[k].get<double>();
  }
  int Int(const char* k, int def) const {
    if (!Has(k)) return def;
    if (!j_[k].is_number_integer()) Fail(k, "must be an integer");
    const auto v = j_[k].get<long long>();
    if (v < 0 || v > 100000) Fail(k, "must be between 0 and 100000");
    return static_cast<int>(v);
  }
  bool Bool(const char* k, bool def) const {
    if (!Has(k)) return def;
    if (!j_[k].is_boolean()) Fail(k, "must be true or false");
    return j_[k].get<bool>();
  }
  std::vector<int> Ints(const char* k, std::vector<int> def) const {
    if (!Has(k)) return def;
    if (!j_[k].is_array() || j_[k].empty()) Fail(k, "must be a non-empty array of integers");
    std::vector<int> v;
    for (std::size_t i = 0; i < j_[k].size(); ++i) {
      const auto& e = j_[k][i];
      if (!e.is_number_integer() || e.get<long long>() < 1 || e.get<long long>() > 10000)
        Fail(std::string(k) + "[" + std::to_string(i) + "]", "must be an integer from 1 to 10000");
      v.push_back(static_cast<int>(e.get<long long>()));
    }
    return v;
  }
  std::vector<std::string> Strings(const char* k) const {
    std::vector<std::string> v;
    if (!Has(k)) return v;
    if (!j_[k].is_array()) Fail(k, "must be an array of names");
    for (std::size_t i = 0; i < j_[k].size(); ++i) {
      if (!j_[k][i].is_string()) Fail(std::string(k) + "[" + std::to_string(i) + "]", "must be a name");
      v.push_back(j_[k][i].get<std::string>());
    }
    return v;
  }
  /// A matrix: rows × cols as an array of rows, or (square) its diagonal as an array of numbers,
  /// or (square) one number for a multiple of the identity.
  Eigen::MatrixXd Matrix(const char* k, Eigen::Index rows, Eigen::Index cols, const std::string& what) const {
    if (!Has(k)) Fail(k, "is missing (" + what + ")");
    const json& v = j_[k];
    auto num = [&](const json& e, const std::string& at) {
      if (!e.is_number() || !std::isfinite(e.get<double>())) Fail(at, "must be a finite number");
      return e.get<double>();
    };
    const std::string size = std::to_string(rows) + "x" + std::to_string(cols);
    if (v.is_number()) {
      if (rows != cols) Fail(k, "must be a " + size + " matrix (" + what + ")");
      return Eigen::MatrixXd::Identity(rows, cols) * num(v, k);
    }
    if (!v.is_array()) Fail(k, "must be a matrix (an array of rows) or, square, its diagonal (" + what + ")");
    if (!v.empty() && v[0].is_array()) {
      if (static_cast<Eigen::Index>(v.size()) != rows)
        Fail(k, "has " + std::to_string(v.size()) + " rows, needs " + size + " (" + what + ")");
      Eigen::MatrixXd M(rows, cols);
      for (Eigen::Index r = 0; r < rows; ++r) {
        const json& row = v[static_cast<std::size_t>(r)];
        const std::string at = std::string(k) + "[" + std::to_string(r) + "]";
        if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != cols)
          Fail(at, "must be a row of " + std::to_string(cols) + " numbers (" + what + ")");
        for (Eigen::Index c = 0; c < cols; ++c)
          M(r, c) = num(row[static_cast<std::size_t>(c)], at + "[" + std::to_string(c) + "]");
      }
      return M;
    }
    if (rows != cols || static_cast<Eigen::Index>(v.size()) != rows)
      Fail(k, "has " + std::to_string(v.size()) + " entries; give the " + size + " matrix" +
                  (rows == cols ? " or its " + std::to_string(rows) + " diagonal entries" : "") + " (" + what + ")");
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) M(i, i) = num(v[static_cast<std::size_t>(i)], std::string(k) + "[" + std::to_string(i) + "]");
    return M;
  }
  /// A matrix of any size (the model's), as an array of rows of equal length.
  Eigen::MatrixXd AnyMatrix(const char* k) const {
    if (!Has(k)) Fail(k, "is missing");
    const json& v = j_[k];
    if (!v.is_array() || v.empty() || !v[0].is_array()) Fail(k, "must be a matrix (an array of rows)");
    const auto cols = v[0].size();
    Eigen::MatrixXd M(static_cast<Eigen::Index>(v.size()), static_cast<Eigen::Index>(cols));
    for (std::size_t r = 0; r < v.size(); ++r) {
      if (!v[r].is_array() || v[r].size() != cols)
        Fail(std::string(k) + "[" + std::to_string(r) + "]", "must be a row of " + std::to_string(cols) + " numbers");
      for (std::size_t c = 0; c < cols; ++c) {
        const json& e = v[r][c];
        if (!e.is_number() || !std::isfinite(e.get<double>()))
          Fail(std::string(k) + "[" + std::to_string(r) + "][" + std::to_string(c) + "]", "must be a finite number");
        M(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = e.get<double>();
      }
    }
    return M;
  }

 private:
  const json& j_;
  std::string path_;
  bool top_{false};
};

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

ControlMode ModeOf(const Fields& f) {
  const json& m = f["mode"];
  if (m.is_number_integer()) {
    const auto v = m.get<long long>();
    if (v < 0 || v > 4) f.Fail("mode", "must be 0-4 (or its name)");
    return static_cast<ControlMode>(v);
  }
  if (m.is_string()) {
    const std::string s = m.get<std::string>();
    for (int i = 0; i <= 4; ++i)
      if (s == ControlModeName(static_cast<ControlMode>(i))) return static_cast<ControlMode>(i);
    f.Fail("mode", "\"" + s + "\" is not a mode (0 state feedback, 1 state feedback with integrators, "
                   "2 observer, 3 observer with integrators, 4 disturbance observer)");
  }
  f.Fail("mode", "must be 0-4 or a mode's name");
}

}  // namespace

MpcConfig MpcConfigFromJson(const json& j, const std::string& where) {
  const Fields f(j, where, true);
  f.Known({"name", "description", "plant", "config", "grade", "model", "sample", "mode", "measured", "controlled",
           "constrained", "horizons", "Q", "R", "W", "V", "limits", "solver", "output_disturbances",
           "soft_penalty", "qp"});
  MpcConfig cfg;
  cfg.name = f.String("name");
  cfg.description = f.String("description");
  cfg.plant = f.String("plant");
  cfg.config = f.String("config");
  cfg.grade = f.String("grade");
  if (!f.Has("mode")) f.Fail("mode", "is missing (0-4)");
  ControllerSpec& s = cfg.spec;
  s.mode = ModeOf(f);
  const bool state_feedback = s.mode == ControlMode::kStateFeedback || s.mode == ControlMode::kStateIntegrators;
  cfg.measured = f.Strings("measured");
  cfg.controlled = f.Strings("controlled");
  cfg.constrained = f.Strings("constrained");
  if (cfg.controlled.empty()) f.Fail("controlled", "is missing: name the controlled outputs");
  if (!state_feedback && cfg.measured.empty()) f.Fail("measured", "is missing: name the measured outputs");

  DiscreteModel& md = s.model;
  if (!cfg.plant.empty() && f.Has("model")) f.Fail("model", "give either \"plant\" or \"model\", not both");
  if (!cfg.plant.empty()) {
    if (!f.Has("sample")) f.Fail("sample", "is missing (the sample h in seconds)");
    const double h = f.Number("sample", 0);
    if (!(h > 0)) f.Fail("sample", "must be a positive number of seconds");
    std::unique_ptr<plants::Plant> plant;
    try {
      plant = plants::MakePlant(cfg.plant, cfg.config);
    } catch (const std::exception& e) {
      f.Fail("plant", e.what());
    }
    if (cfg.grade.empty()) f.Fail("grade", "is missing: the grade the controller is designed at");
    plants::Grade grade;
    try {
      grade = plant->SolveGrade(plant->grade_spec(cfg.grade));
    } catch (const std::exception& e) {
      f.Fail("grade", e.what());
    }
    md = Linearize(*plant, grade, h, {});
    Eigen::MatrixXd hx;
    plant->CalcOutputJacobian(grade.x, &hx);
    std::vector<std::string> outputs, states;
    for (const auto& q : plant->outputs()) outputs.push_back(q.name);
    for (const auto& q : plant->states()) states.push_back(q.name);
    auto rows = [&](const std::vector<std::string>& names, const char* key, std::vector<bool>* is_state,
                    Eigen::VectorXd* op) {
      Eigen::MatrixXd C(static_cast<Eigen::Index>(names.size()), md.n());
      op->resize(C.rows());
      for (std::size_t i = 0; i < names.size(); ++i) {
        const auto r = static_cast<Eigen::Index>(i);
        if (const int o = plant->FindOutput(names[i]); o >= 0) {
          C.row(r) = hx.row(o);
          (*op)(r) = grade.y(o);
          is_state->push_back(false);
        } else if (const int x = plant->FindState(names[i]); x >= 0) {
          C.row(r) = Eigen::RowVectorXd::Unit(md.n(), x);
          (*op)(r) = grade.x(x);
          is_state->push_back(true);
        } else {
          f.Fail(std::string(key) + "[" + std::to_string(i) + "]",
                 "'" + names[i] + "' is not an output or a state of " + cfg.plant + " (outputs " + Join(outputs) +
                     "; states " + Join(states) + ")");
        }
      }
      return C;
    };
    md.Cy = rows(cfg.measured, "measured", &cfg.measured_is_state, &cfg.y_op);
    md.Cz = rows(cfg.controlled, "controlled", &cfg.controlled_is_state, &cfg.z_op);
    md.Cc = rows(cfg.constrained, "constrained", &cfg.constrained_is_state, &cfg.zc_op);
    md.Dz = Eigen::MatrixXd::Zero(md.Cz.rows(), md.m());
    md.Dc = Eigen::MatrixXd::Zero(md.Cc.rows(), md.m());
    cfg.inputs = md.inputs;
    cfg.u_op = grade.u;
  } else {
    if (!f.Has("model")) f.Fail("plant", "is missing: name a plant (and its grade), or give the model as matrices");
    const Fields m(f["model"], f.At("model"));
    m.Known({"h", "A", "B", "Cy", "Cz", "Cc", "inputs", "states"});
    md.h = m.Number("h", 0);
    if (!(md.h > 0)) m.Fail("h", "must be a positive number of seconds (the sample)");
    if (f.Has("sample") && std::abs(f.Number("sample", 0) - md.h) > 0) f.Fail("sample", "differs from model.h");
    md.A = m.AnyMatrix("A");
    md.B = m.AnyMatrix("B");
    md.Cz = m.AnyMatrix("Cz");
    md.Cy = m.Has("Cy") ? m.AnyMatrix("Cy") : Eigen::MatrixXd(0, md.A.cols());
    md.Cc = m.Has("Cc") ? m.AnyMatrix("Cc") : Eigen::MatrixXd(0, md.A.cols());
    md.Dz = Eigen::MatrixXd::Zero(md.Cz.rows(), md.B.cols());
    md.Dc = Eigen::MatrixXd::Zero(md.Cc.rows(), md.B.cols());
    if (const std::string why = md.Check(); !why.empty()) m.Fail("", why);
    cfg.inputs = m.Strings("inputs");
    if (cfg.inputs.empty())
      for (Eigen::Index i = 0; i < md.m(); ++i) cfg.inputs.push_back("u" + std::to_string(i + 1));
    if (static_cast<Eigen::Index>(cfg.inputs.size()) != md.m())
      m.Fail("inputs", "names " + std::to_string(cfg.inputs.size()) + " inputs, B has " + std::to_string(md.m()));
    md.inputs = cfg.inputs;
    md.states = m.Strings("states");
    auto named = [&](const std::vector<std::string>& names, const Eigen::MatrixXd& C, const char* key,
                     std::vector<bool>* is_state, Eigen::VectorXd* op) {
      if (static_cast<Eigen::Index>(names.size()) != C.rows())
        f.Fail(key, "names " + std::to_string(names.size()) + " variables, the model has " + std::to_string(C.rows()));
      is_state->assign(names.size(), false);
      *op = Eigen::VectorXd::Zero(C.rows());
    };
    named(cfg.measured, md.Cy, "measured", &cfg.measured_is_state, &cfg.y_op);
    named(cfg.controlled, md.Cz, "controlled", &cfg.controlled_is_state, &cfg.z_op);
    named(cfg.constrained, md.Cc, "constrained", &cfg.constrained_is_state, &cfg.zc_op);
    cfg.u_op = Eigen::VectorXd::Zero(md.m());
  }
  md.outputs = cfg.measured;

  // Horizons, weights, covariances.
  if (!f.Has("horizons")) f.Fail("horizons", "is missing (hp, hu; hw, z_blocking, u_blocking optional)");
  {
    const Fields h(f["horizons"], f.At("horizons"));
    h.Known({"hw", "hp", "z_blocking", "hu", "u_blocking"});
    if (!h.Has("hp") || !h.Has("hu")) h.Fail("", "needs hp and hu");
    s.horizons.hw = h.Int("hw", 1);
    s.horizons.hp = h.Int("hp", 1);
    s.horizons.z_blocking = h.Ints("z_blocking", {1});
    s.horizons.hu = h.Int("hu", 1);
    s.horizons.u_blocking = h.Ints("u_blocking", {1});
  }
  const Eigen::Index pz = md.Cz.rows(), m = md.m(), py = md.Cy.rows();
  if (s.mode == ControlMode::kDisturbanceObserver && pz != m)
    f.Fail("controlled", "the disturbance observer (mode 4): as many controlled outputs as inputs are needed (" +
                             std::to_string(pz) + " controlled, " + std::to_string(m) + " inputs)");
  const bool integrators = s.mode == ControlMode::kStateIntegrators || s.mode == ControlMode::kObserverIntegrators;
  const Eigen::Index nq = integrators ? 2 * pz : pz;
  s.weights.Q = f.Matrix("Q", nq, nq, integrators ? "the controlled outputs, then their integrators" : "the controlled outputs");
  s.weights.R = f.Matrix("R", m, m, "the moves of the inputs");
  if (s.mode == ControlMode::kObserver || s.mode == ControlMode::kObserverIntegrators ||
      s.mode == ControlMode::kDisturbanceObserver) {
    s.output_disturbances = f.Bool("output_disturbances", true);
    const Eigen::Index pa = s.mode == ControlMode::kDisturbanceObserver && s.output_disturbances ? py - pz : 0;
    const Eigen::Index nw = md.n() + (s.mode == ControlMode::kDisturbanceObserver ? pa + m : 0);
    s.W = f.Matrix("W", nw, nw,
                   s.mode == ControlMode::kDisturbanceObserver ? "the states, the output disturbances, the input disturbances"
                                                               : "the states");
    s.V = f.Matrix("V", py, py, "the measured outputs");
  } else {
    if (f.Has("W") || f.Has("V")) f.Fail(f.Has("W") ? "W" : "V", "is not used in state feedback (modes 0, 1)");
  }

  // Limits by name, in plant units: inputs {min, max, move_min, move_max} (min and max default
  // to the plant input's range), constrained outputs {min, max}.
  s.limits.u_min = Eigen::VectorXd::Constant(m, -kInf);
  s.limits.u_max = Eigen::VectorXd::Constant(m, kInf);
  s.limits.du_min = Eigen::VectorXd::Constant(m, -kInf);
  s.limits.du_max = Eigen::VectorXd::Constant(m, kInf);
  s.limits.z_min = Eigen::VectorXd::Constant(md.Cc.rows(), -kInf);
  s.limits.z_max = Eigen::VectorXd::Constant(md.Cc.rows(), kInf);
  if (!cfg.plant.empty()) {
    const auto plant = plants::MakePlant(cfg.plant, cfg.config);
    for (Eigen::Index i = 0; i < m; ++i) {
      const auto& q = plant->inputs()[static_cast<std::size_t>(i)];
      s.limits.u_min(i) = q.min - cfg.u_op(i);
      s.limits.u_max(i) = q.max - cfg.u_op(i);
    }
  }
  if (f.Has("limits")) {
    const Fields l(f["limits"], f.At("limits"));
    for (auto it = f["limits"].begin(); it != f["limits"].end(); ++it) {
      const std::string key = it.key();
      const Fields b(it.value(), l.At(key));
      int input = -1, zc = -1;
      for (std::size_t i = 0; i < cfg.inputs.size(); ++i)
        if (cfg.inputs[i] == key) input = static_cast<int>(i);
      for (std::size_t i = 0; i < cfg.constrained.size(); ++i)
        if (cfg.constrained[i] == key) zc = static_cast<int>(i);
      if (input >= 0) {
        b.Known({"min", "max", "move_min", "move_max"});
        if (b.Has("min")) s.limits.u_min(input) = b.Number("min", 0) - cfg.u_op(input);
        if (b.Has("max")) s.limits.u_max(input) = b.Number("max", 0) - cfg.u_op(input);
        if (b.Has("move_min")) s.limits.du_min(input) = b.Number("move_min", 0);
        if (b.Has("move_max")) s.limits.du_max(input) = b.Number("move_max", 0);
      } else if (zc >= 0) {
        b.Known({"min", "max"});
        if (b.Has("min")) s.limits.z_min(zc) = b.Number("min", 0) - cfg.zc_op(zc);
        if (b.Has("max")) s.limits.z_max(zc) = b.Number("max", 0) - cfg.zc_op(zc);
      } else {
        l.Fail(key, "is not an input (" + Join(cfg.inputs) + ") or a constrained output (" +
                        (cfg.constrained.empty() ? std::string("none") : Join(cfg.constrained)) + ")");
      }
    }
  }

  const std::string solver = f.String("solver", "active-set");
  if (solver == "active-set") s.solver = QpSolver::kActiveSet;
  else if (solver == "interior-point") s.solver = QpSolver::kInteriorPoint;
  else f.Fail("solver", "must be \"active-set\" or \"interior-point\", not \"" + solver + "\"");
  s.soft_penalty = f.Number("soft_penalty", s.soft_penalty);
  if (f.Has("qp")) {
    const Fields q(f["qp"], f.At("qp"));
    q.Known({"max_iterations", "tolerance"});
    s.qp.max_iterations = q.Int("max_iterations", s.qp.max_iterations);
    s.qp.tolerance = q.Number("tolerance", s.qp.tolerance);
    if (!(s.qp.tolerance > 0)) q.Fail("tolerance", "must be positive");
  }
  // What the controller itself refuses (sizes, definiteness, the mode's conditions).
  try {
    (void)Controller::Make(s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument((where.empty() ? "" : where + ": ") + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error((where.empty() ? "" : where + ": ") + e.what());
  }
  return cfg;
}

MpcConfig LoadMpcConfig(const std::string& path) {
  std::string text, why;
  if (!ReadTextFile(path, &text, &why)) throw std::invalid_argument(path + ": " + why);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(path + ": not valid JSON: " + e.what());
  }
  return MpcConfigFromJson(j, path);
}

DiscreteModel LinearizeForController(const MpcConfig& cfg, const plants::Plant& plant) {
  if (cfg.plant.empty()) throw std::invalid_argument("the controller's model is given as matrices: there is no plant to linearize");
  const plants::Grade grade = plant.SolveGrade(plant.grade_spec(cfg.grade));
  DiscreteModel md = Linearize(plant, grade, cfg.spec.model.h, {});
  const bool state = cfg.spec.mode == ControlMode::kStateFeedback || cfg.spec.mode == ControlMode::kStateIntegrators;
  if (state) {
    md.Cy = Eigen::MatrixXd::Identity(md.n(), md.n());
    return md;
  }
  Eigen::MatrixXd hx;
  plant.CalcOutputJacobian(grade.x, &hx);
  md.Cy.resize(static_cast<Eigen::Index>(cfg.measured.size()), md.n());
  for (std::size_t i = 0; i < cfg.measured.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    const int k = cfg.measured_is_state[i] ? plant.FindState(cfg.measured[i]) : plant.FindOutput(cfg.measured[i]);
    if (k < 0) throw std::invalid_argument("the plant has no " + std::string(cfg.measured_is_state[i] ? "state" : "output") + " '" + cfg.measured[i] + "'");
    md.Cy.row(r) = cfg.measured_is_state[i] ? Eigen::RowVectorXd(Eigen::RowVectorXd::Unit(md.n(), k)) : Eigen::RowVectorXd(hx.row(k));
  }
  return md;
}

Eigen::VectorXd Pick(const plants::Plant& plant, const std::vector<std::string>& names, const std::vector<bool>& is_state,
                     const Eigen::VectorXd& x) {
  Eigen::VectorXd y;
  plant.CalcOutputs(x, &y);
  Eigen::VectorXd v(static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const int k = is_state[i] ? plant.FindState(names[i]) : plant.FindOutput(names[i]);
    if (k < 0) throw std::invalid_argument("'" + names[i] + "' is not " + (is_state[i] ? "a state" : "an output") + " of the plant");
    v(static_cast<Eigen::Index>(i)) = is_state[i] ? x(k) : y(k);
  }
  return v;
}

}  // namespace gradeflow::mpc
