#include "mpc/dcs_block.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/text.h"
#include "mpc/config.h"
#include "mpc/controller.h"

namespace gradeflow::mpc {
namespace {

using Json = nlohmann::json;
using gradeflow::ValueType;

constexpr const char* kOwner = plants::Dcs::kOwner;

std::optional<double> Opt(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

Json Numbers(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

// Reads an array of numbers; false (with why) when it is not one.
bool ReadNumbers(const Json& j, const char* key, Eigen::VectorXd* out, std::string* why) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_array()) {
    *why = std::string("\"") + key + "\" is missing or not an array";
    return false;
  }
  out->resize(static_cast<Eigen::Index>(it->size()));
  for (std::size_t i = 0; i < it->size(); ++i) {
    if (!(*it)[i].is_number()) {
      *why = std::string("\"") + key + "\"[" + std::to_string(i) + "] is not a number";
      return false;
    }
    (*out)(static_cast<Eigen::Index>(i)) = (*it)[i].get<double>();
  }
  if (!out->allFinite()) {
    *why = std::string("\"") + key + "\" is not finite";
    return false;
  }
  return true;
}

class MpcBlock final : public plants::DcsBlock {
 public:
  MpcBlock(const plants::DcsBlockConfig& bc, const plants::Plant& plant, tags::TagTable* table)
      : name_(bc.name), table_(table) {
    Json j;
    try {
      j = Json::parse(bc.json);
    } catch (const Json::parse_error& e) {
      throw std::invalid_argument(bc.where + ": not valid JSON: " + e.what());
    }
    static constexpr const char* kKnown[] = {"name", "description", "mode", "controller"};
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!it.key().empty() && it.key()[0] == '_') continue;
      if (std::find_if(std::begin(kKnown), std::end(kKnown), [&](const char* k) { return it.key() == k; }) ==
          std::end(kKnown))
        throw std::invalid_argument(bc.where + ": unknown key \"" + it.key() +
                                    "\" (known: name, description, mode, controller)");
    }
    if (auto d = j.find("description"); d != j.end()) {
      if (!d->is_string()) throw std::invalid_argument(bc.where + ": \"description\" must be a string");
      description_ = d->get<std::string>();
    }
    if (auto m = j.find("mode"); m != j.end()) {
      const auto mode = m->is_string() ? plants::ParseLoopMode(m->get<std::string>()) : std::nullopt;
      if (!mode) throw std::invalid_argument(bc.where + ": \"mode\" must be \"auto\" or \"manual\"");
      mode_ = *mode;
    }
    auto c = j.find("controller");
    if (c == j.end()) throw std::invalid_argument(bc.where + ": missing \"controller\" (a controller file's JSON, or its path)");
    if (c->is_string()) {
      cfg_ = LoadMpcConfig(c->get<std::string>());
    } else if (c->is_object()) {
      cfg_ = MpcConfigFromJson(*c, bc.where + ": controller");
    } else {
      throw std::invalid_argument(bc.where + ": \"controller\" must be an object (a controller file's JSON) or a path");
    }
    const std::string w = bc.where + " (" + name_ + ")";
    if (!cfg_.plant.empty() && cfg_.plant != plant.name())
      throw std::invalid_argument(w + ": its controller is designed for plant '" + cfg_.plant + "', not '" +
                                  plant.name() + "'");
    const ControllerSpec& spec = cfg_.spec;
    state_feedback_ = spec.mode == ControlMode::kStateFeedback || spec.mode == ControlMode::kStateIntegrators;
    if (state_feedback_ && spec.model.x0.size() != plant.num_states())
      throw std::invalid_argument(w + ": state feedback (mode " + std::to_string(static_cast<int>(spec.mode)) +
                                  ") needs the plant's whole state; the model has " +
                                  std::to_string(spec.model.x0.size()) + " states, the plant " +
                                  std::to_string(plant.num_states()));
    controller_ = std::make_unique<Controller>(Controller::Make(spec));

    // Inputs it drives, and their limits (the controller file's, in plant units).
    const auto m = static_cast<std::size_t>(spec.model.m());
    if (cfg_.inputs.size() != m) throw std::invalid_argument(w + ": the controller names " + std::to_string(cfg_.inputs.size()) + " inputs for a model with " + std::to_string(m));
    for (std::size_t i = 0; i < m; ++i) {
      const int jn = plant.FindInput(cfg_.inputs[i]);
      if (jn < 0) throw std::invalid_argument(w + ": '" + cfg_.inputs[i] + "' is not an input of plant '" + plant.name() + "'");
      inputs_.push_back(jn);
      const plants::Quantity& q = plant.inputs()[static_cast<std::size_t>(jn)];
      const auto ei = static_cast<Eigen::Index>(i);
      lo_.push_back(std::max(q.min, spec.limits.u_min.size() ? spec.limits.u_min(ei) + cfg_.u_op(ei) : q.min));
      hi_.push_back(std::min(q.max, spec.limits.u_max.size() ? spec.limits.u_max(ei) + cfg_.u_op(ei) : q.max));
      if (!(lo_.back() <= hi_.back())) throw std::invalid_argument(w + ": the limits of '" + cfg_.inputs[i] + "' leave no value");
    }
    // What it measures: the named tags (modes 2-4) or every state (modes 0, 1).
    auto find = [&](const std::string& n) {
      auto k = table_->Find(n);
      if (!k) throw std::invalid_argument(w + ": '" + n + "' is not a tag of plant '" + plant.name() + "'");
      return *k;
    };
    if (state_feedback_) {
      for (const auto& q : plant.states()) measured_.push_back(find(q.name));
    } else {
      for (const auto& n : cfg_.measured) measured_.push_back(find(n));
    }
    for (const auto& n : cfg_.controlled) controlled_.push_back(find(n));

    // Its tags.
    const std::string what = description_.empty() ? name_ : name_ + " (" + description_ + ")";
    mode_tag_ = table_->Declare({name_ + ".mode", ValueType::kInt, "", "mode of " + what + ": 0 manual, 1 auto",
                                 0.0, 1.0, static_cast<double>(mode_)});
    for (std::size_t i = 0; i < cfg_.controlled.size(); ++i) {
      const std::string& z = cfg_.controlled[i];
      const tags::TagInfo zi = table_->info(controlled_[i]);  // a copy: Declare grows the table
      sp_.push_back(table_->Declare({name_ + "." + z + "_sp", ValueType::kReal, zi.unit,
                                     "set point of " + z + " for " + what, zi.min, zi.max, 0}));
      pv_.push_back(table_->Declare({name_ + "." + z + "_pv", ValueType::kReal, zi.unit,
                                     z + " at " + name_ + "'s last sample", zi.min, zi.max, 0}));
      table_->SetReadOnly(pv_.back(), "is " + name_ + "'s measurement of " + z);
      pred_.push_back(table_->Declare({name_ + "." + z + "_pred", ValueType::kReal, zi.unit,
                                       z + " predicted by " + name_ + " at the end of its horizon", {}, {}, 0}));
      table_->SetReadOnly(pred_.back(), "is " + name_ + "'s prediction");
    }
    for (std::size_t i = 0; i < m; ++i) {
      const std::string& u = cfg_.inputs[i];
      out_tag_.push_back(table_->Declare({name_ + "." + u + "_out", ValueType::kReal,
                                          plant.inputs()[static_cast<std::size_t>(inputs_[i])].unit,
                                          "input to " + u + " from " + what + " (written by the operator in manual)",
                                          Opt(lo_[i]), Opt(hi_[i]), 0}));
      if (auto in = table_->Find(u))
        table_->SetReadOnly(*in, "is driven by block " + name_ + " (write " + name_ + "." + u + "_out with " +
                                     name_ + ".mode = 0, manual)");
    }
    auto status = [&](const std::string& n, ValueType t, const char* unit, const std::string& desc) {
      const std::size_t k = table_->Declare({name_ + "." + n, t, unit, desc, {}, {}, 0});
      table_->SetReadOnly(k, "is computed by " + name_);
      return k;
    };
    iterations_tag_ = status("iterations", ValueType::kInt, "", "QP iterations of " + name_ + " at its last sample");
    solve_tag_ = status("solve_us", ValueType::kReal, "us", "time of " + name_ + "'s last sample (observer and QP)");
    active_tag_ = status("active", ValueType::kInt, "", "active constraint rows of " + name_ + "'s last QP");
    status_tag_ = status("status", ValueType::kInt, "", "QP status of " + name_ + ": 0 optimal, 1 infeasible, 2 iteration limit, 3 invalid");
    fallback_tag_ = status("fallback", ValueType::kInt, "", "fallback of " + name_ + ": 0 none, 1 output constraints softened, 2 input held");
    alarm_tag_ = status("alarm", ValueType::kBool, "", name_ + " needed a fallback, or a measurement was bad");
    out_lock_ = "is computed by " + name_ + " in auto; set " + name_ + ".mode = 0 (manual) to write it";
    out_.assign(m, 0.0);
    meas_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(measured_.size()));
    r_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(controlled_.size()));
    u_dev_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m));
    h_ = spec.model.h;
  }

  const std::string& name() const override { return name_; }
  const std::vector<int>& driven_inputs() const override { return inputs_; }

  void Start(double t, const Eigen::VectorXd& inputs) override {
    for (std::size_t i = 0; i < inputs_.size(); ++i) {
      out_[i] = std::clamp(inputs(inputs_[i]), lo_[i], hi_[i]);
      u_dev_(static_cast<Eigen::Index>(i)) = out_[i] - cfg_.u_op(static_cast<Eigen::Index>(i));
      table_->Write(out_tag_[i], out_[i], t, kOwner);
    }
    controller_->Reset(u_dev_);
    for (std::size_t i = 0; i < controlled_.size(); ++i) {
      const double z = table_->value(controlled_[i]);
      table_->Write(sp_[i], z, t, kOwner);
      table_->Write(pv_[i], z, t, kOwner);
      table_->Write(pred_[i], z, t, kOwner);
    }
    table_->Write(mode_tag_, static_cast<double>(mode_), t, kOwner);
    for (std::size_t k : {iterations_tag_, solve_tag_, active_tag_, status_tag_, fallback_tag_, alarm_tag_})
      table_->Write(k, 0, t, kOwner);
    UpdateOutputLock(mode_);
    start_ = t;
    last_ = t;
    count_ = 0;
    next_due_ = t;
    started_ = true;
  }

  bool Due(double t) const override {
    return started_ && t >= next_due_ - 1e-9 * std::max(1.0, std::abs(t));
  }

  void Execute(double t) override {
    const plants::LoopMode mode = table_->value(mode_tag_) >= 0.5 ? plants::LoopMode::kAuto : plants::LoopMode::kManual;
    UpdateOutputLock(mode);
    // The measurement, in deviations; a bad or non-finite one is passed on as NaN (a held sample).
    bool bad = false;
    for (std::size_t i = 0; i < measured_.size(); ++i) {
      const auto ei = static_cast<Eigen::Index>(i);
      const std::size_t k = measured_[i];
      const double op = state_feedback_ ? cfg_.spec.model.x0(ei) : cfg_.y_op(ei);
      const bool good = table_->quality(k) == tags::Quality::kGood && std::isfinite(table_->value(k));
      bad |= !good;
      meas_(ei) = good ? table_->value(k) - op : std::numeric_limits<double>::quiet_NaN();
    }
    for (std::size_t i = 0; i < controlled_.size(); ++i) {
      const auto ei = static_cast<Eigen::Index>(i);
      const double z = table_->value(controlled_[i]);
      table_->Write(pv_[i], z, t, kOwner);
      // In manual the set point follows the measurement (bumpless return to auto).
      if (mode == plants::LoopMode::kManual && table_->quality(controlled_[i]) == tags::Quality::kGood)
        table_->Write(sp_[i], z, t, kOwner);
      r_(ei) = table_->value(sp_[i]) - cfg_.z_op(ei);
    }
    const ControlStep& s = controller_->Update(meas_, r_);
    if (mode == plants::LoopMode::kAuto) {
      bool clipped = false;
      for (std::size_t i = 0; i < inputs_.size(); ++i) {
        const auto ei = static_cast<Eigen::Index>(i);
        const double u = s.u(ei) + cfg_.u_op(ei);
        out_[i] = std::clamp(u, lo_[i], hi_[i]);
        clipped |= out_[i] != u;
        u_dev_(ei) = out_[i] - cfg_.u_op(ei);
        table_->Write(out_tag_[i], out_[i], t, kOwner);
      }
      if (clipped) controller_->Track(u_dev_);
    } else {
      for (std::size_t i = 0; i < inputs_.size(); ++i) {
        const auto ei = static_cast<Eigen::Index>(i);
        const double manual = table_->value(out_tag_[i]);
        out_[i] = std::clamp(std::isfinite(manual) ? manual : out_[i], lo_[i], hi_[i]);
        u_dev_(ei) = out_[i] - cfg_.u_op(ei);
        if (out_[i] != manual) table_->Write(out_tag_[i], out_[i], t, kOwner);
      }
      controller_->Track(u_dev_);  // the observer saw the operator's input
    }
    // The prediction at the end of the horizon: the last cost sample's z.
    const auto pz = static_cast<Eigen::Index>(controlled_.size());
    for (std::size_t i = 0; i < controlled_.size(); ++i) {
      const auto ei = static_cast<Eigen::Index>(i);
      const double p = s.z_pred.size() >= pz ? s.z_pred(s.z_pred.size() - pz + ei) + cfg_.z_op(ei)
                                             : table_->value(pred_[i]);
      if (std::isfinite(p)) table_->Write(pred_[i], p, t, kOwner);
    }
    table_->Write(iterations_tag_, s.iterations, t, kOwner);
    table_->Write(solve_tag_, s.solve_seconds * 1e6, t, kOwner);
    table_->Write(active_tag_, static_cast<double>(s.active.size()), t, kOwner);
    table_->Write(status_tag_, static_cast<double>(s.status), t, kOwner);
    table_->Write(fallback_tag_, static_cast<double>(s.fallback), t, kOwner);
    const double alarm = bad || s.fallback != ControlStep::Fallback::kNone ? 1 : 0;
    if (table_->value(alarm_tag_) != alarm) table_->Write(alarm_tag_, alarm, t, kOwner);
    last_ = t;
    // Due times are start + k·h (counted, so that they do not drift by rounding).
    const double eps = 1e-9 * std::max(1.0, std::abs(t));
    count_ = std::max(count_, static_cast<long long>(std::floor((t - start_) / h_)));  // after a long pause: no loop
    while (start_ + static_cast<double>(count_) * h_ <= t + eps) ++count_;
    next_due_ = start_ + static_cast<double>(count_) * h_;
  }

  double next_due() const override { return next_due_; }
  std::size_t alarm_tag() const override { return alarm_tag_; }
  std::string alarm_message() const override {
    const ControlStep& s = controller_->last_step();
    switch (s.fallback) {
      case ControlStep::Fallback::kSoftened:
        return name_ + ": the output constraints could not be met and were softened (largest violation " +
               FormatSignificant(s.violation, 3) + "): " + s.message;
      case ControlStep::Fallback::kHeld:
        return name_ + ": the last input is held: " + s.message;
      case ControlStep::Fallback::kNone:
        break;
    }
    return name_ + ": a measurement is bad";
  }
  double output(std::size_t k) const override { return out_[k]; }

  std::string Save() const override {
    const Controller::State c = controller_->Save();
    Json j;
    j["started"] = started_;
    j["start"] = start_;
    j["last"] = last_;
    j["count"] = count_;
    j["next_due"] = next_due_;
    j["out"] = out_;
    j["xi"] = Numbers(c.xi);
    j["warm"] = c.warm;
    if (c.warm) {
      j["start_x"] = Numbers(c.start_x);
      j["start_active"] = c.start_active;
    }
    return j.dump();
  }

  bool Fits(const std::string& text, std::string* why) const override {
    Parsed p;
    return Parse(text, &p, why);
  }

  void Restore(const std::string& text) override {
    Parsed p;
    std::string why;
    if (!Parse(text, &p, &why)) throw std::invalid_argument(why);
    controller_->Restore(p.c);
    started_ = p.started;
    start_ = p.start;
    last_ = p.last;
    count_ = p.count;
    next_due_ = p.next_due;
    out_ = p.out;
    for (std::size_t i = 0; i < out_.size(); ++i)
      u_dev_(static_cast<Eigen::Index>(i)) = out_[i] - cfg_.u_op(static_cast<Eigen::Index>(i));
    UpdateOutputLock(table_->value(mode_tag_) >= 0.5 ? plants::LoopMode::kAuto : plants::LoopMode::kManual);
  }

 private:
  struct Parsed {
    bool started{false};
    double start{0}, last{0}, next_due{0};
    long long count{0};
    std::vector<double> out;
    Controller::State c;
  };

  bool Parse(const std::string& text, Parsed* p, std::string* why) const {
    Json j;
    try {
      j = Json::parse(text);
    } catch (const Json::parse_error& e) {
      *why = std::string("not valid JSON: ") + e.what();
      return false;
    }
    if (!j.is_object()) {
      *why = "not an object";
      return false;
    }
    auto number = [&](const char* k, double* v) {
      auto it = j.find(k);
      if (it == j.end() || !it->is_number() || !std::isfinite(it->get<double>())) {
        *why = std::string("\"") + k + "\" is missing or not a finite number";
        return false;
      }
      *v = it->get<double>();
      return true;
    };
    auto flag = [&](const char* k, bool* v) {
      auto it = j.find(k);
      if (it == j.end() || !it->is_boolean()) {
        *why = std::string("\"") + k + "\" is missing or not true/false";
        return false;
      }
      *v = it->get<bool>();
      return true;
    };
    double count = 0;
    if (!flag("started", &p->started) || !number("start", &p->start) || !number("last", &p->last) ||
        !number("count", &count) || !number("next_due", &p->next_due) || !flag("warm", &p->c.warm))
      return false;
    // The samples counted since the start: start + count·h is the next due time, one or two
    // samples after the last (anything else is not a state this block saved).
    const double done = (p->last - p->start) / h_;  // samples from the start to the last one
    if (count < 0 || count != std::floor(count) || count < done - 1e-6 || count > done + 2 || count > 9.0e15) {
      *why = "\"count\" must be a whole number of samples from the start to just after the last one";
      return false;
    }
    p->count = static_cast<long long>(count);
    Eigen::VectorXd out;
    if (!ReadNumbers(j, "out", &out, why) || !ReadNumbers(j, "xi", &p->c.xi, why)) return false;
    if (static_cast<std::size_t>(out.size()) != out_.size()) {
      *why = std::to_string(out.size()) + " output(s) saved, the block drives " + std::to_string(out_.size());
      return false;
    }
    p->out.assign(out.data(), out.data() + out.size());
    for (std::size_t i = 0; i < p->out.size(); ++i)
      if (p->out[i] < lo_[i] || p->out[i] > hi_[i]) {
        *why = "the saved output to " + cfg_.inputs[i] + " lies outside its limits";
        return false;
      }
    if (p->c.warm) {
      if (!ReadNumbers(j, "start_x", &p->c.start_x, why)) return false;
      auto a = j.find("start_active");
      if (a == j.end() || !a->is_array()) {
        *why = "\"start_active\" is missing or not an array";
        return false;
      }
      for (const auto& r : *a) {
        if (!r.is_number_integer()) {
          *why = "\"start_active\" holds a value that is not a row number";
          return false;
        }
        p->c.start_active.push_back(r.get<int>());
      }
    }
    return controller_->Fits(p->c, why);
  }

  void UpdateOutputLock(plants::LoopMode mode) {
    for (std::size_t k : out_tag_) {
      const bool locked = !table_->locked_by(k).empty();
      if (mode == plants::LoopMode::kAuto && !locked)
        table_->Lock(k, kOwner, out_lock_);
      else if (mode != plants::LoopMode::kAuto && locked)
        table_->Unlock(k);
    }
  }

  std::string name_, description_;
  tags::TagTable* table_;
  MpcConfig cfg_;
  plants::LoopMode mode_{plants::LoopMode::kAuto};
  bool state_feedback_{false};
  std::unique_ptr<Controller> controller_;
  std::vector<int> inputs_;
  std::vector<double> lo_, hi_, out_;
  std::vector<std::size_t> measured_, controlled_, sp_, pv_, pred_, out_tag_;
  std::size_t mode_tag_{0}, iterations_tag_{0}, solve_tag_{0}, active_tag_{0}, status_tag_{0}, fallback_tag_{0},
      alarm_tag_{0};
  std::string out_lock_;
  Eigen::VectorXd meas_, r_, u_dev_;
  double h_{1};
  double start_{0}, last_{0}, next_due_{0};
  long long count_{0};
  bool started_{false};
};

}  // namespace

std::unique_ptr<plants::DcsBlock> MakeDcsBlock(const plants::DcsBlockConfig& config, const plants::Plant& plant,
                                               tags::TagTable* table) {
  if (config.type != "mpc")
    throw std::invalid_argument(config.where + ": a block of type '" + config.type + "' is not an MPC block");
  return std::make_unique<MpcBlock>(config, plant, table);
}

}  // namespace gradeflow::mpc
