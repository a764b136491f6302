#include "host/journal.h"
#include "host/predicted_json.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "base/text.h"
#include "engine/json.h"

namespace gradeflow::host {

using Json = nlohmann::ordered_json;

namespace {

[[noreturn]] void Bad(const std::string& where, const std::string& why) {
  throw std::invalid_argument("journal: " + where + ": " + why);
}

const Json& Field(const Json& j, const char* key, const std::string& where) {
  if (!j.is_object()) Bad(where, "is not an object");
  auto it = j.find(key);
  if (it == j.end()) Bad(where + "." + key, "missing");
  return *it;
}

double Number(const Json& v, const std::string& where) {
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) {
    const auto& s = v.get_ref<const std::string&>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
  }
  Bad(where, "is not a number");
}

const char* QualityText(tags::Quality q) { return tags::QualityName(q); }

tags::Quality ParseQuality(const std::string& s, const std::string& where) {
  for (auto q : {tags::Quality::kGood, tags::Quality::kBad, tags::Quality::kStale})
    if (s == tags::QualityName(q)) return q;
  Bad(where, "unknown quality '" + s + "'");
}

/// {name: value} of a vector over named quantities.
Json Named(const std::vector<plants::Quantity>& qs, const std::vector<double>& v) {
  Json o = Json::object();
  for (std::size_t i = 0; i < qs.size() && i < v.size(); ++i) o[qs[i].name] = JournalNumber(v[i]);
  return o;
}

std::vector<double> FromNamed(const Json& j, const char* key,
                              const std::vector<plants::Quantity>& qs, const std::string& where) {
  const Json& o = Field(j, key, where);
  const std::string w = where + "." + key;
  if (!o.is_object()) Bad(w, "is not an object");
  for (auto it = o.begin(); it != o.end(); ++it) {
    bool known = false;
    for (const auto& q : qs) known |= q.name == it.key();
    if (!known) Bad(w + "." + it.key(), "this plant has no such quantity");
  }
  std::vector<double> v;
  for (const auto& q : qs) v.push_back(JournalGetNumber(o, q.name.c_str(), w));
  return v;
}

Json Numbers(const std::vector<double>& v) {
  Json a = Json::array();
  for (double x : v) a.push_back(JournalNumber(x));
  return a;
}

std::vector<double> FromNumbers(const Json& j, const char* key, const std::string& where) {
  const Json& a = Field(j, key, where);
  if (!a.is_array()) Bad(where + "." + key, "is not an array");
  std::vector<double> v;
  for (std::size_t i = 0; i < a.size(); ++i)
    v.push_back(Number(a[i], where + "." + key + "[" + std::to_string(i) + "]"));
  return v;
}

}  // namespace

Json JournalNumber(double v) {
  if (std::isfinite(v)) return v;
  if (std::isnan(v)) return "nan";
  return v > 0 ? "inf" : "-inf";
}

double JournalGetNumber(const Json& j, const char* key, const std::string& where) {
  return Number(Field(j, key, where), where + "." + key);
}

std::string JournalGetString(const Json& j, const char* key, const std::string& where) {
  const Json& v = Field(j, key, where);
  if (!v.is_string()) Bad(where + "." + key, "is not a string");
  return v.get<std::string>();
}

bool JournalGetBool(const Json& j, const char* key, const std::string& where) {
  const Json& v = Field(j, key, where);
  if (!v.is_boolean()) Bad(where + "." + key, "is not true or false");
  return v.get<bool>();
}

std::int64_t JournalGetInt(const Json& j, const char* key, const std::string& where) {
  const Json& v = Field(j, key, where);
  if (!v.is_number_integer()) Bad(where + "." + key, "is not an integer");
  return v.get<std::int64_t>();
}

Json SimulatorStateToJson(const plants::SimulatorState& s, const plants::Simulator& sim) {
  const plants::Plant& p = sim.plant();
  const plants::Dcs& dcs = sim.dcs();
  // The loops' mode, sp, ff and out from the saved tags (never the live table: any thread).
  auto tag = [&](std::size_t i) { return i < s.tags.size() ? s.tags[i].value : 0.0; };
  Json j;
  j["started"] = s.started;
  j["time"] = JournalNumber(s.time);
  j["hold"] = JournalNumber(s.hold);
  j["inputs"] = Named(p.inputs(), s.inputs);
  j["offset"] = Named(p.states(), s.offset);
  Json d = Json::array();
  for (std::size_t k = 0; k < s.disturbances_applied.size(); ++k)
    d.push_back({{"disturbance", k < sim.options().disturbances.size()
                                     ? plants::ToString(sim.options().disturbances[k])
                                     : std::string()},
                 {"applied", s.disturbances_applied[k] != 0}});
  j["disturbances"] = d;
  Json words = Json::array();
  for (std::uint64_t w : s.noise_state) words.push_back(std::to_string(w));
  j["noise"] = {{"state", words}, {"spare", JournalNumber(s.noise_spare)},
                {"has_spare", s.noise_has_spare}};
  const plants::IntegratorState& in = s.integrator;
  Json ij;
  ij["started"] = in.started;
  ij["time"] = JournalNumber(in.time);
  ij["x"] = Named(p.states(), in.x);
  Json held = Json::object();
  for (std::size_t i = 0; i < p.states().size() && i < in.held.size(); ++i)
    held[p.states()[i].name] = in.held[i];
  ij["held"] = held;
  ij["offset"] = Named(p.states(), in.offset);
  ij["last_step"] = JournalNumber(in.last_step);
  ij["jacobian_valid"] = in.jacobian_valid;
  ij["jacobian"] = Numbers(in.jacobian);
  ij["jacobian_x"] = Numbers(in.jacobian_x);
  ij["jacobian_u"] = Numbers(in.jacobian_u);
  j["integrator"] = ij;
  Json dj;
  dj["started"] = s.dcs.started;
  dj["last"] = JournalNumber(s.dcs.last);
  dj["start"] = JournalNumber(s.dcs.start);
  dj["count"] = s.dcs.count;
  dj["next_due"] = JournalNumber(s.dcs.next_due);
  Json loops = Json::array();
  for (std::size_t k = 0; k < s.dcs.loops.size() && k < dcs.num_loops(); ++k) {
    const auto& lt = dcs.tags(k);
    const auto& pid = s.dcs.loops[k];
    // mode, sp, ff and out are the loop's tags (restored from "tags"); listed here to be read.
    loops.push_back({{"name", dcs.config().loops[k].name},
                     {"mode", plants::LoopModeName(tag(lt.mode) >= 0.5
                                                       ? plants::LoopMode::kAuto
                                                       : plants::LoopMode::kManual)},
                     {"sp", JournalNumber(tag(lt.sp))},
                     {"ff", JournalNumber(tag(lt.ff))},
                     {"out", JournalNumber(tag(lt.out))},
                     {"output", JournalNumber(s.dcs.out[k])},
                     {"integral", JournalNumber(pid.integral)},
                     {"derivative", JournalNumber(pid.derivative)},
                     {"pv_prev", JournalNumber(pid.pv_prev)},
                     {"pid_started", pid.started}});
  }
  dj["loops"] = loops;
  // The controller blocks (the MPC): each block's own document, with its name. Written only
  // when the DCS has blocks, so a journal of the PI loops alone is as before.
  if (!s.dcs.blocks.empty()) {
    Json blocks = Json::array();
    for (std::size_t k = 0; k < s.dcs.blocks.size() && k < dcs.num_blocks(); ++k)
      blocks.push_back({{"name", dcs.block(k).name()}, {"state", Json::parse(s.dcs.blocks[k])}});
    dj["blocks"] = blocks;
  }
  j["dcs"] = dj;
  Json tj = Json::array();
  for (const auto& t : s.tags)
    tj.push_back({{"name", t.name}, {"value", JournalNumber(t.value)},
                  {"t", JournalNumber(t.timestamp)}, {"quality", QualityText(t.quality)},
                  {"writer", t.writer}, {"owner", t.claimant}});
  j["tags"] = tj;
  return j;
}

plants::SimulatorState SimulatorStateFromJson(const Json& j, const plants::Simulator& sim) {
  const std::string w = "simulator";
  if (!j.is_object()) Bad(w, "is not an object");
  const plants::Plant& p = sim.plant();
  const plants::Dcs& dcs = sim.dcs();
  plants::SimulatorState s;
  s.started = JournalGetBool(j, "started", w);
  s.time = JournalGetNumber(j, "time", w);
  s.hold = JournalGetNumber(j, "hold", w);
  s.inputs = FromNamed(j, "inputs", p.inputs(), w);
  s.offset = FromNamed(j, "offset", p.states(), w);
  const Json& d = Field(j, "disturbances", w);
  if (!d.is_array()) Bad(w + ".disturbances", "is not an array");
  const auto& configured = sim.options().disturbances;
  if (d.size() != configured.size())
    Bad(w + ".disturbances", std::to_string(d.size()) + " saved, " +
                                 std::to_string(configured.size()) + " given with --disturb");
  for (std::size_t k = 0; k < d.size(); ++k) {
    const std::string wk = w + ".disturbances[" + std::to_string(k) + "]";
    const std::string text = JournalGetString(d[k], "disturbance", wk);
    if (text != plants::ToString(configured[k]))
      Bad(wk, "'" + text + "' was saved, '" + plants::ToString(configured[k]) + "' is given");
    s.disturbances_applied.push_back(JournalGetBool(d[k], "applied", wk) ? 1 : 0);
  }
  const Json& noise = Field(j, "noise", w);
  const Json& words = Field(noise, "state", w + ".noise");
  if (!words.is_array() || words.size() != 4) Bad(w + ".noise.state", "needs 4 words");
  for (const auto& word : words) {
    if (!word.is_string()) Bad(w + ".noise.state", "a word is not a decimal string");
    try {
      std::size_t used = 0;
      const std::string& text = word.get_ref<const std::string&>();
      s.noise_state.push_back(std::stoull(text, &used));
      if (used != text.size()) throw std::invalid_argument(text);
    } catch (const std::exception&) {
      Bad(w + ".noise.state", "a word is not a decimal number");
    }
  }
  s.noise_spare = JournalGetNumber(noise, "spare", w + ".noise");
  s.noise_has_spare = JournalGetBool(noise, "has_spare", w + ".noise");

  const std::string wi = w + ".integrator";
  const Json& ij = Field(j, "integrator", w);
  plants::IntegratorState& in = s.integrator;
  in.started = JournalGetBool(ij, "started", wi);
  in.time = JournalGetNumber(ij, "time", wi);
  in.x = FromNamed(ij, "x", p.states(), wi);
  const Json& held = Field(ij, "held", wi);
  for (const auto& q : p.states()) {
    const std::int64_t h = JournalGetInt(held, q.name.c_str(), wi + ".held");
    if (h < -1 || h > 1) Bad(wi + ".held." + q.name, "must be -1, 0 or 1");
    in.held.push_back(static_cast<int>(h));
  }
  in.offset = FromNamed(ij, "offset", p.states(), wi);
  in.last_step = JournalGetNumber(ij, "last_step", wi);
  in.jacobian_valid = JournalGetBool(ij, "jacobian_valid", wi);
  in.jacobian = FromNumbers(ij, "jacobian", wi);
  in.jacobian_x = FromNumbers(ij, "jacobian_x", wi);
  in.jacobian_u = FromNumbers(ij, "jacobian_u", wi);

  const std::string wd = w + ".dcs";
  const Json& dj = Field(j, "dcs", w);
  s.dcs.started = JournalGetBool(dj, "started", wd);
  s.dcs.last = JournalGetNumber(dj, "last", wd);
  s.dcs.start = JournalGetNumber(dj, "start", wd);
  s.dcs.count = JournalGetInt(dj, "count", wd);
  s.dcs.next_due = JournalGetNumber(dj, "next_due", wd);
  const Json& loops = Field(dj, "loops", wd);
  if (!loops.is_array()) Bad(wd + ".loops", "is not an array");
  if (loops.size() != dcs.num_loops())
    Bad(wd + ".loops", std::to_string(loops.size()) + " loop(s) saved, the DCS '" +
                           dcs.config().name + "' has " + std::to_string(dcs.num_loops()));
  for (std::size_t k = 0; k < loops.size(); ++k) {
    const std::string wk = wd + ".loops[" + std::to_string(k) + "]";
    const std::string name = JournalGetString(loops[k], "name", wk);
    if (name != dcs.config().loops[k].name)
      Bad(wk, "loop '" + name + "' saved, the DCS has '" + dcs.config().loops[k].name + "' here");
    plants::PidState pid;
    pid.integral = JournalGetNumber(loops[k], "integral", wk);
    pid.derivative = JournalGetNumber(loops[k], "derivative", wk);
    pid.pv_prev = JournalGetNumber(loops[k], "pv_prev", wk);
    pid.started = JournalGetBool(loops[k], "pid_started", wk);
    s.dcs.loops.push_back(pid);
    s.dcs.out.push_back(JournalGetNumber(loops[k], "output", wk));
  }
  const std::size_t nb = dcs.num_blocks();
  if (nb > 0 || dj.contains("blocks")) {
    const Json& blocks = Field(dj, "blocks", wd);
    if (!blocks.is_array()) Bad(wd + ".blocks", "is not an array");
    if (blocks.size() != nb)
      Bad(wd + ".blocks", std::to_string(blocks.size()) + " block(s) saved, the DCS '" +
                              dcs.config().name + "' has " + std::to_string(nb));
    for (std::size_t k = 0; k < nb; ++k) {
      const std::string wk = wd + ".blocks[" + std::to_string(k) + "]";
      const std::string name = JournalGetString(blocks[k], "name", wk);
      if (name != dcs.block(k).name())
        Bad(wk, "block '" + name + "' saved, the DCS has '" + dcs.block(k).name() + "' here");
      std::string state = Field(blocks[k], "state", wk).dump();
      if (std::string why; !dcs.block(k).Fits(state, &why)) Bad(wk + ".state", why);
      s.dcs.blocks.push_back(std::move(state));
    }
  }
  const Json& tj = Field(j, "tags", w);
  if (!tj.is_array()) Bad(w + ".tags", "is not an array");
  for (std::size_t k = 0; k < tj.size(); ++k) {
    const std::string wk = w + ".tags[" + std::to_string(k) + "]";
    plants::SavedTag t;
    t.name = JournalGetString(tj[k], "name", wk);
    t.value = JournalGetNumber(tj[k], "value", wk);
    t.timestamp = JournalGetNumber(tj[k], "t", wk);
    t.quality = ParseQuality(JournalGetString(tj[k], "quality", wk), wk + ".quality");
    t.writer = JournalGetString(tj[k], "writer", wk);
    t.claimant = JournalGetString(tj[k], "owner", wk);
    s.tags.push_back(std::move(t));
  }
  return s;
}

Json PredictedTablesJson(const PredictedTables& tables) {
  Json a = Json::array();
  if (!tables) return a;
  for (const auto& p : *tables) {
    Json pts = Json::array();
    for (const auto& [t, v] : p.points) pts.push_back(Json::array({t, v}));
    a.push_back({{"tag", p.tag}, {"step", p.step}, {"points", std::move(pts)}});
  }
  return a;
}

namespace {

PredictedTables PredictedFromJson(const Json& j, const std::string& where) {
  if (!j.is_array()) Bad(where, "is not an array");
  auto tables = std::make_shared<std::vector<PredictedTable>>();
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string w = where + "[" + std::to_string(i) + "]";
    PredictedTable p;
    p.tag = JournalGetString(j[i], "tag", w);
    p.step = JournalGetString(j[i], "step", w);
    const Json& pts = Field(j[i], "points", w);
    if (!pts.is_array()) Bad(w + ".points", "is not an array");
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Json& pt = pts[k];
      if (!pt.is_array() || pt.size() != 2 || !pt[0].is_number() || !pt[1].is_number())
        Bad(w + ".points[" + std::to_string(k) + "]", "is not a [time, value] pair of numbers");
      p.points.emplace_back(pt[0].get<double>(), pt[1].get<double>());
    }
    tables->push_back(std::move(p));
  }
  return tables;
}

Json AlarmToJson(const Alarm& a) {
  return {{"id", a.id}, {"key", a.key}, {"kind", a.kind}, {"source", a.source},
          {"priority", a.priority}, {"message", a.message}, {"run", a.run},
          {"engine_alarm", a.engine_alarm}, {"active", a.active},
          {"acknowledged", a.acked}, {"shelved", a.shelved},
          {"shelved_until", JournalNumber(a.shelved_until)}, {"raised", a.raised},
          {"cleared", a.cleared ? Json(*a.cleared) : Json(nullptr)}};
}

Alarm AlarmFromJson(const Json& aj, const std::string& wk) {
  Alarm a;
  a.id = JournalGetInt(aj, "id", wk);
  a.key = JournalGetString(aj, "key", wk);
  a.kind = JournalGetString(aj, "kind", wk);
  a.source = JournalGetString(aj, "source", wk);
  a.priority = JournalGetString(aj, "priority", wk);
  a.message = JournalGetString(aj, "message", wk);
  a.run = JournalGetString(aj, "run", wk);
  a.engine_alarm = JournalGetInt(aj, "engine_alarm", wk);
  a.active = JournalGetBool(aj, "active", wk);
  a.acked = JournalGetBool(aj, "acknowledged", wk);
  a.shelved = JournalGetBool(aj, "shelved", wk);
  a.shelved_until = JournalGetNumber(aj, "shelved_until", wk);
  a.raised = JournalGetNumber(aj, "raised", wk);
  if (aj.contains("cleared") && !aj["cleared"].is_null()) a.cleared = JournalGetNumber(aj, "cleared", wk);
  return a;
}

JournalRun RunFromJson(const Json& rj, const std::string& wk) {
  JournalRun r;
  r.id = JournalGetString(rj, "id", wk);
  r.chart_id = JournalGetString(rj, "chart", wk);
  r.chart_hash = JournalGetString(rj, "chart_hash", wk);
  r.mode = JournalGetString(rj, "mode", wk);
  r.user = JournalGetString(rj, "user", wk);
  r.from = JournalGetString(rj, "from", wk);
  r.to = JournalGetString(rj, "to", wk);
  r.started = JournalGetNumber(rj, "started", wk);
  r.started_wall = JournalGetNumber(rj, "started_wall", wk);
  r.owner = rj.contains("owner") && rj["owner"].is_string() ? rj["owner"].get<std::string>()
                                                           : "chart:" + r.id;
  r.predicted = PredictedFromJson(Field(rj, "predicted", wk), wk + ".predicted");
  // Optional: a journal of an earlier build of this version has none of them (0 and none).
  auto seconds = [&](const char* key) {
    const double v = JournalGetNumber(rj, key, wk);
    if (!std::isfinite(v) || v < 0)
      throw std::invalid_argument("journal: " + wk + "." + key + ": " + FormatSignificant(v, 6) +
                                  " is not a time (finite, not negative)");
    return v;
  };
  if (rj.contains("change_started") && !rj["change_started"].is_null())
    r.change_started = seconds("change_started");
  if (rj.contains("held")) r.held = seconds("held");
  if (rj.contains("waited")) r.waited = seconds("waited");
  const nlohmann::json state = Field(rj, "state", wk);
  try {
    r.state = engine::StateFromJson(state);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("run " + r.id + " (chart '" + r.chart_id + "'): " + e.what());
  }
  return r;
}

}  // namespace

Json JournalToJson(const Journal& c, const plants::Simulator* sim,
                   const std::vector<std::string>& trend_columns) {
  Json j;
  j["format"] = kJournalFormat;
  j["version"] = kJournalVersion;
  j["saved"] = c.saved;
  j["plant"] = {{"plant", c.plant.plant}, {"config", c.plant.config}, {"dcs", c.plant.dcs},
                {"start_grade", c.plant.start_grade}};
  if (!c.plant.device.empty()) j["plant"]["device"] = c.plant.device;
  j["period"] = c.period;
  j["scan"] = c.scan;
  j["time"] = c.time;
  j["plant_error"] = c.plant_error;
  const std::vector<plants::SavedTag>& saved_tags = sim ? c.sim.tags : c.field_tags;
  if (sim) {
    j["simulator"] = SimulatorStateToJson(c.sim, *sim);
  } else {
    Json tj = Json::array();
    for (const auto& t : c.field_tags)
      tj.push_back({{"name", t.name}, {"value", JournalNumber(t.value)}, {"writer", t.writer}, {"owner", t.claimant}});
    j["field"] = {{"device", c.plant.device}, {"tags", std::move(tj)}};
  }
  Json columns = Json::array();
  for (const auto& name : trend_columns) columns.push_back(name);
  Json runs = Json::array();
  for (const auto& r : c.runs) {
    Json claims = Json::array();
    for (const auto& t : saved_tags)
      if (t.claimant == r.owner) claims.push_back(t.name);
    Json rj;
    rj["id"] = r.id;
    rj["chart"] = r.chart_id;
    rj["chart_hash"] = r.chart_hash;
    rj["mode"] = r.mode;
    rj["user"] = r.user;
    rj["from"] = r.from;
    rj["to"] = r.to;
    rj["started"] = r.started;
    rj["started_wall"] = r.started_wall;
    rj["run_state"] = engine::RunStateName(r.state.run_state);
    rj["owner"] = r.owner;
    rj["claims"] = std::move(claims);  // for the reader: the owners are restored with the tags
    rj["trend_columns"] = columns;
    rj["predicted"] = PredictedTablesJson(r.predicted);
    rj["change_started"] = r.change_started ? JournalNumber(*r.change_started) : Json(nullptr);
    rj["held"] = JournalNumber(r.held);
    rj["waited"] = JournalNumber(r.waited);
    rj["state"] = engine::StateToJson(r.state);
    runs.push_back(std::move(rj));
  }
  j["runs"] = std::move(runs);
  Json alarms = Json::array();
  for (const auto& a : c.alarms) alarms.push_back(AlarmToJson(a));
  j["alarms"] = std::move(alarms);
  j["next_alarm"] = c.next_alarm;
  j["event_seq"] = c.event_seq;
  j["next_run"] = c.next_run;
  return j;
}

Journal JournalFromJson(const Json& j, const JournalPlant& server, double server_period,
                        const plants::Simulator* simulator) {
  const std::string w = "journal";
  if (!j.is_object() || !j.contains("format") || j["format"] != kJournalFormat)
    throw std::invalid_argument("it is not a gradeflow recovery journal");
  if (JournalGetInt(j, "version", w) != kJournalVersion)
    throw std::invalid_argument("version " + j["version"].dump() + " (this program reads " +
                                std::to_string(kJournalVersion) + ")");
  Journal out;
  // What it fits, first: a journal of another plant does not name this plant's quantities.
  const Json& pj = Field(j, "plant", w);
  out.plant.start_grade =
      pj.contains("start_grade") && pj["start_grade"].is_string() ? pj["start_grade"].get<std::string>() : "";
  auto fits = [](const char* key, const std::string& saved, const std::string& now) {
    if (saved != now)
      throw std::invalid_argument("it was saved for " + std::string(key) + " '" + saved +
                                  "', this server runs " + key + " '" + now + "'");
  };
  out.plant.plant = JournalGetString(pj, "plant", w + ".plant");
  fits("plant", out.plant.plant, server.plant);
  out.plant.config = JournalGetString(pj, "config", w + ".plant");
  fits("config", out.plant.config, server.config);
  out.plant.dcs = JournalGetString(pj, "dcs", w + ".plant");
  fits("dcs", out.plant.dcs, server.dcs);
  out.plant.device = pj.contains("device") ? JournalGetString(pj, "device", w + ".plant") : "";
  if (out.plant.device != server.device)
    throw std::invalid_argument(
        "it was saved by a server " +
        (out.plant.device.empty() ? std::string("simulating the plant") : "on the device " + out.plant.device) +
        ", this server " + (server.device.empty() ? std::string("simulates the plant") : "runs on the device " + server.device));
  out.period = JournalGetNumber(j, "period", w);
  if (out.period != server_period)
    throw std::invalid_argument("it was saved with a base scan period of " + FormatSignificant(out.period, 6) +
                                " s, this server scans every " + FormatSignificant(server_period, 6) + " s");
  out.scan = JournalGetInt(j, "scan", w);
  out.time = JournalGetNumber(j, "time", w);
  out.saved = JournalGetNumber(j, "saved", w);
  if (!std::isfinite(out.time) || out.time < 0)
    throw std::invalid_argument("journal.time: " + FormatSignificant(out.time, 6) +
                                " is not a plant time (finite, >= 0)");
  if (out.scan < 0) throw std::invalid_argument("journal.scan: " + std::to_string(out.scan) + " is negative");
  if (simulator) {
    out.sim = SimulatorStateFromJson(Field(j, "simulator", w), *simulator);
    const plants::SimulatorState& sim = out.sim;
    // What the journal says of the plant must be a state the plant can be in.
    if (!std::isfinite(sim.time) || sim.time < 0 || !std::isfinite(sim.integrator.time) ||
        sim.integrator.time < 0)
      throw std::invalid_argument("journal.simulator.time: not a plant time (finite, >= 0)");
    const auto& qs = simulator->plant().states();
    for (std::size_t i = 0; i < qs.size() && i < sim.integrator.x.size(); ++i) {
      const double x = sim.integrator.x[i];
      const double tol = 1e-6 * std::max(1.0, std::abs(x));
      if (!std::isfinite(x) || x < qs[i].min - tol || x > qs[i].max + tol)
        throw std::invalid_argument("journal.simulator.integrator.x." + qs[i].name + ": " +
                                    FormatSignificant(x, 6) + " " + qs[i].unit + " is outside the plant's bounds [" +
                                    FormatSignificant(qs[i].min, 6) + ", " + FormatSignificant(qs[i].max, 6) + "]");
    }
  } else {
    const std::string wf = w + ".field";
    const Json& f = Field(j, "field", w);
    const Json& ts = Field(f, "tags", wf);
    if (!ts.is_array()) Bad(wf + ".tags", "is not an array");
    for (std::size_t k = 0; k < ts.size(); ++k) {
      const std::string wk = wf + ".tags[" + std::to_string(k) + "]";
      plants::SavedTag t;
      t.name = JournalGetString(ts[k], "name", wk);
      // (absent in a journal written before the values were kept: not restored)
      t.value = ts[k].contains("value") ? JournalGetNumber(ts[k], "value", wk) : std::nan("");
      t.writer = JournalGetString(ts[k], "writer", wk);
      t.claimant = JournalGetString(ts[k], "owner", wk);
      out.field_tags.push_back(std::move(t));
    }
  }
  const Json& rs = Field(j, "runs", w);
  if (!rs.is_array()) throw std::invalid_argument("journal.runs: is not an array");
  for (std::size_t k = 0; k < rs.size(); ++k)
    out.runs.push_back(RunFromJson(rs[k], "journal.runs[" + std::to_string(k) + "]"));
  const Json& as = Field(j, "alarms", w);
  if (!as.is_array()) throw std::invalid_argument("journal.alarms: is not an array");
  for (std::size_t k = 0; k < as.size(); ++k)
    out.alarms.push_back(AlarmFromJson(as[k], "journal.alarms[" + std::to_string(k) + "]"));
  out.next_alarm = JournalGetInt(j, "next_alarm", w);
  const std::int64_t event_seq = JournalGetInt(j, "event_seq", w);
  out.next_run = JournalGetInt(j, "next_run", w);
  if (event_seq < 0 || out.next_alarm < 1 || out.next_run < 1)
    throw std::invalid_argument("journal: negative counters");
  out.event_seq = static_cast<std::uint64_t>(event_seq);
  out.plant_error = JournalGetString(j, "plant_error", w);
  return out;
}

}  // namespace gradeflow::host
