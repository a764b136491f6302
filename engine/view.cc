#include "engine/view.h"

namespace gradeflow::engine {

std::vector<SuggestionView> NamedPreviews(const Instance& in,
                                          const std::vector<WritePreview>& previews) {
  std::vector<SuggestionView> v;
  v.reserve(previews.size());
  for (const auto& p : previews)
    v.push_back({in.chart().step_id(p.step), p.tag, p.value, p.present, p.distance()});
  return v;
}

InstanceView View(const Instance& in) {
  const auto& c = in.chart();
  const auto& s = in.state();
  InstanceView v;
  v.chart = c.name();
  v.run_state = s.run_state;
  v.mode = s.mode;
  v.scan = s.scan;
  v.time = s.clock;
  v.chart_time = s.chart_time;
  v.active_steps.reserve(s.active_list.size());
  for (Index a : s.active_list)
    v.active_steps.push_back({c.step_id(a), s.chart_time - s.activated_at[static_cast<std::size_t>(a)],
                              in.EffectiveModeOfStep(a)});
  for (std::size_t i = 0; i < s.macro_mode.size(); ++i)
    if (s.macro_mode[i])
      v.macro_modes.emplace_back(c.step_id(static_cast<Index>(i)),
                                 static_cast<charts::Mode>(s.macro_mode[i] - 1));
  for (const auto& r : s.requests)
    v.requests.push_back({r.seq, c.transition_id(r.transition), r.since, r.acknowledged,
                          in.Describe(r.transition)});
  for (const auto& a : s.alarms) v.alarms.push_back({a.seq, c.step_id(a.step), a.raised, a.blocking});
  v.suggestions = NamedPreviews(in, in.Suggestions());
  const auto& L = c.layout();
  for (std::size_t i = 0; i < c.def().variables.size(); ++i)
    v.variables.emplace_back(c.def().variables[i].name, s.slots[L.variables_begin + i]);
  for (std::size_t i = 0; i < s.break_step.size(); ++i)
    if (s.break_step[i]) v.break_steps.push_back(c.step_id(static_cast<Index>(i)));
  for (std::size_t i = 0; i < s.break_transition.size(); ++i)
    if (s.break_transition[i]) v.break_transitions.push_back(c.transition_id(static_cast<Index>(i)));
  if (s.paused_transition != kNone) v.paused_transition = c.transition_id(s.paused_transition);
  if (s.paused_step != kNone) v.paused_step = c.step_id(s.paused_step);
  for (Index t : s.held_back) v.held_back.push_back(c.transition_id(t));
  v.advance = s.advance;
  return v;
}

}  // namespace gradeflow::engine
