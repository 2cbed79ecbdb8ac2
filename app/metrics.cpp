#include "metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

#include "juggler/common/json.hpp"

namespace juggler::app {
namespace {

constexpr double kDropBelowHome_m = 0.5;  // the definition of a drop
constexpr double kDropRadius_m = 0.8;

double percentile(std::vector<std::int64_t> v, double p) {
  if (v.empty()) return 0.0;
  const auto k =
      static_cast<std::size_t>(std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]);
}

}  // namespace

MetricsRecorder::MetricsRecorder(const core::RobotModel& model, [[maybe_unused]] double period_s,
                                 double axis_x, double axis_y, double paddle_home_z_m,
                                 double settle_s, std::size_t expected_cycles, double target_apex_m)
    : model_(model),
      axis_x_(axis_x),
      axis_y_(axis_y),
      home_z_(paddle_home_z_m),
      settle_s_(settle_s),
      target_apex_m_(target_apex_m) {
  step_ns_.reserve(expected_cycles);
}

bool MetricsRecorder::add(const MetricSample& s) {
  Summary& m = summary_;
  m.sim_time_s = s.t_s;
  if (s.core_step_ns > 0) step_ns_.push_back(s.core_step_ns);

  const double lateral = std::hypot(s.ball_m.x() - axis_x_, s.ball_m.y() - axis_y_);
  EndReason ends = EndReason::kNone;
  if (!s.ball_known) {
    // nothing to score about the ball this cycle
  } else if (s.hits > m.hits) {
    last_lateral_m_ = lateral;
    if (s.t_s >= settle_s_) lateral_.push_back(lateral);
    if (flight_start_s_ >= settle_s_) {
      apex_.push_back(flight_max_z_ - home_z_);
      // The flight that just ended: it must have risen above both the paddle's home and its
      // own start (a dribble on a raised paddle starts high and rises millimetres).
      const double rise = std::min(flight_max_z_ - home_z_, flight_max_z_ - flight_start_z_);
      min_rise_ = std::min(min_rise_, rise);
      if (rise < kMinApexFraction * target_apex_m_) ends = EndReason::kStalled;
    }
    flight_start_s_ = s.t_s;
    flight_start_z_ = s.ball_m.z();
    flight_max_z_ = s.ball_m.z();
    hit_onset_s_ = s.t_s;
    m.hits = s.hits;
  } else {
    flight_max_z_ = std::max(flight_max_z_, s.ball_m.z());
  }
  if (s.in_contact && hit_onset_s_ >= 0.0) {
    const double contact_s = s.t_s - hit_onset_s_;
    m.max_contact_s = std::max(m.max_contact_s, contact_s);
    if (contact_s > kMaxContact_s) ends = EndReason::kCarried;
  }

  if (s.command_sent) {
    // Limit violations are the command-stream monitor's count (run.cpp), not recomputed here.
    for (int i = 0; i < core::kJoints; ++i) {
      const core::Joint& j = model_.joints[static_cast<std::size_t>(i)];
      m.max_joint_velocity_ratio =
          std::max(m.max_joint_velocity_ratio, std::abs(s.qd_cmd[i]) / j.qd_max_rad_s);
    }
  }
  for (int i = 0; i < core::kJoints; ++i) {
    const double ratio =
        std::abs(s.qd_measured[i]) / model_.joints[static_cast<std::size_t>(i)].qd_max_rad_s;
    m.max_measured_joint_velocity_ratio = std::max(m.max_measured_joint_velocity_ratio, ratio);
  }

  if (s.ball_known && (s.ball_m.z() < home_z_ - kDropBelowHome_m || lateral > kDropRadius_m)) {
    ends = EndReason::kDropped;
  }
  if (m.end_reason == EndReason::kNone && ends != EndReason::kNone) {
    m.end_reason = ends;
    m.time_to_end_s = s.t_s;
    if (ends == EndReason::kDropped) {
      m.dropped = true;
      m.time_to_drop_s = s.t_s;
    }
    return true;
  }
  return false;
}

double MetricsRecorder::lateral_rms_so_far() const noexcept {
  if (lateral_.empty()) return 0.0;
  double sq = 0.0;
  for (double d : lateral_) sq += d * d;
  return std::sqrt(sq / static_cast<double>(lateral_.size()));
}

const char* to_string(EndReason r) noexcept {
  switch (r) {
    case EndReason::kNone: return "none";
    case EndReason::kDropped: return "dropped";
    case EndReason::kCarried: return "carried";
    case EndReason::kStalled: return "stalled";
    case EndReason::kNoBall: return "no_ball";
    case EndReason::kHomeNotReached: return "home_not_reached";
    case EndReason::kUnreachable: return "unreachable";
  }
  return "none";
}

Summary MetricsRecorder::finish(double wall_time_s) const {
  Summary m = summary_;
  m.min_flight_rise_m = min_rise_ < 1e8 ? min_rise_ : 0.0;
  m.wall_time_s = wall_time_s;
  m.real_time_factor = wall_time_s > 0.0 ? m.sim_time_s / wall_time_s : 0.0;
  m.lateral_samples = lateral_.size();
  m.lateral_rms_m = lateral_rms_so_far();
  m.lateral_max_m = lateral_.empty() ? 0.0 : *std::max_element(lateral_.begin(), lateral_.end());
  m.apex_samples = apex_.size();
  if (!apex_.empty()) {
    const double n = static_cast<double>(apex_.size());
    const double mean = std::accumulate(apex_.begin(), apex_.end(), 0.0) / n;
    double var = 0.0;
    for (double a : apex_) var += (a - mean) * (a - mean);
    m.apex_height_mean_m = mean;
    m.apex_height_std_m = std::sqrt(var / n);
  }
  m.core_step_ns_median = percentile(step_ns_, 0.5);
  m.core_step_ns_p99 = percentile(step_ns_, 0.99);
  m.core_step_ns_max =
      step_ns_.empty() ? 0.0
                       : static_cast<double>(*std::max_element(step_ns_.begin(), step_ns_.end()));
  return m;
}

namespace {

// The summary's JSON fields, in the order they are written (README "Reading the summary"); `S` is
// Summary or const Summary. Fields with a JSON form of their own are wrapped.
template <class T>
struct NullUnless {  // null unless `present`
  T& value;
  bool present;
};
template <class B>
struct Choice {  // a bool written as one of two names
  B& value;
  const char* yes;
  const char* no;
};
template <class T>
NullUnless<T> null_unless(T& value, bool present) {
  return {value, present};
}
template <class B>
Choice<B> choice(B& value, const char* yes, const char* no) {
  return {value, yes, no};
}
template <class E, class N>
struct FlattenedFigures {  // the numbers' and the names' entries as top-level fields, by name
  E& numbers;
  N& names;
};
template <class E, class N>
FlattenedFigures<E, N> flattened(E& numbers, N& names) {
  return {numbers, names};
}

template <class S, class F>
void for_each_field(S& s, F&& f) {
  f("deployment", s.deployment);
  f("run_mode", s.run_mode);
  f("operation_mode", s.operation_mode);
  f("scored_from", choice(s.scored_from_truth, "ground_truth", "estimate"));
  f("sim_time_s", s.sim_time_s);
  f("wall_time_s", s.wall_time_s);
  f("real_time_factor", s.real_time_factor);
  f("hits", s.hits);
  f("dropped", s.dropped);
  f("time_to_drop_s", null_unless(s.time_to_drop_s, s.dropped));
  f("end_reason", s.end_reason);
  f("time_to_end_s", null_unless(s.time_to_end_s, s.end_reason != EndReason::kNone));
  f("min_flight_rise_m", s.min_flight_rise_m);
  f("max_contact_s", s.max_contact_s);
  f("apex_height_mean_m", s.apex_height_mean_m);
  f("apex_height_std_m", s.apex_height_std_m);
  f("lateral_rms_m", s.lateral_rms_m);
  f("lateral_max_m", s.lateral_max_m);
  f("max_joint_velocity_ratio", s.max_joint_velocity_ratio);
  f("limit_violations", s.limit_violations);
  f("core_step_ns_median", s.core_step_ns_median);
  f("core_step_ns_p99", s.core_step_ns_p99);
  f("core_step_ns_max", s.core_step_ns_max);
  f("rt_heap_allocations", s.rt_heap_allocations);
  f("plant_heap_allocations", s.plant_heap_allocations);
  f("faults", s.faults);
  f("apex_samples", s.apex_samples);
  f("lateral_samples", s.lateral_samples);
  f("max_measured_joint_velocity_ratio", s.max_measured_joint_velocity_ratio);
  f("", flattened(s.extra, s.names));
  f("interrupted", s.interrupted);
  f("final_mode", s.final_mode);
}

struct JsonWriter {
  common::Json& j;
  void operator()(const char* key, const std::string& v) { j[key] = v; }
  void operator()(const char* key, bool v) { j[key] = v; }
  void operator()(const char* key, double v) { j[key] = common::json_number(v); }
  void operator()(const char* key, std::uint64_t v) { j[key] = v; }
  void operator()(const char* key, NullUnless<const double> v) {
    j[key] = v.present ? common::json_number(v.value) : common::Json(nullptr);
  }
  void operator()(const char* key, Choice<const bool> v) { j[key] = v.value ? v.yes : v.no; }
  void operator()(const char* key, EndReason v) {
    j[key] = v == EndReason::kNone ? common::Json(nullptr) : common::Json(to_string(v));
  }
  void operator()(const char* key, const std::map<std::string, std::uint64_t>& faults) {
    j[key] = common::Json::object();
    for (const auto& [kind, n] : faults) j[key][kind] = n;
  }
  void operator()(const char*, FlattenedFigures<const std::map<std::string, double>,
                                                const std::map<std::string, std::string>>
                                   figures) {
    // Merged in name order (the JSON keeps insertion order); a name "" is null.
    auto n = figures.numbers.begin();
    auto t = figures.names.begin();
    while (n != figures.numbers.end() || t != figures.names.end()) {
      if (t == figures.names.end() || (n != figures.numbers.end() && n->first < t->first)) {
        j[n->first] = common::json_number(n->second);
        ++n;
      } else {
        j[t->first] = t->second.empty() ? common::Json(nullptr) : common::Json(t->second);
        ++t;
      }
    }
  }
};

// Reads what JsonWriter wrote; a field absent or null keeps its default.
struct JsonReader {
  const common::Json& j;
  std::vector<std::string> known;  // the fields read so far (the rest are `extra`)
  const common::Json* field(const char* key) {
    known.emplace_back(key);
    const auto it = j.find(key);
    return it == j.end() || it->is_null() ? nullptr : &*it;
  }
  void operator()(const char* key, std::string& v) {
    if (const common::Json* x = field(key)) v = x->get<std::string>();
  }
  void operator()(const char* key, bool& v) {
    if (const common::Json* x = field(key)) v = x->get<bool>();
  }
  void operator()(const char* key, double& v) {
    if (const common::Json* x = field(key)) v = x->get<double>();
  }
  void operator()(const char* key, std::uint64_t& v) {
    if (const common::Json* x = field(key)) v = x->get<std::uint64_t>();
  }
  void operator()(const char* key, NullUnless<double> v) { (*this)(key, v.value); }
  void operator()(const char* key, Choice<bool> v) {
    if (const common::Json* x = field(key)) v.value = x->get<std::string>() == v.yes;
  }
  void operator()(const char* key, EndReason& v) {
    v = EndReason::kNone;
    const common::Json* x = field(key);
    if (x == nullptr) return;
    const std::string name = x->get<std::string>();
    for (EndReason r : {EndReason::kDropped, EndReason::kCarried, EndReason::kStalled,
                        EndReason::kNoBall, EndReason::kHomeNotReached, EndReason::kUnreachable}) {
      if (name == to_string(r)) v = r;
    }
    if (v == EndReason::kNone) throw std::runtime_error("unknown end_reason \"" + name + "\"");
  }
  void operator()(const char* key, std::map<std::string, std::uint64_t>& faults) {
    if (const common::Json* x = field(key)) {
      for (const auto& [kind, n] : x->items()) faults[kind] = n.get<std::uint64_t>();
    }
  }
  void operator()(
      const char*,
      FlattenedFigures<std::map<std::string, double>, std::map<std::string, std::string>>) {
  }  // after the rest
};

}  // namespace

std::string to_json(const Summary& s) {
  common::Json j = common::Json::object();
  for_each_field(s, JsonWriter{j});
  return j.dump(2) + "\n";
}

Summary summary_from_json(const std::string& text) {
  Summary s;
  try {
    const common::Json j = common::Json::parse(text);
    if (!j.is_object()) throw std::runtime_error("not a JSON object");
    JsonReader reader{j, {}};
    for_each_field(s, reader);
    for (const auto& [key, v] : j.items()) {
      if (std::find(reader.known.begin(), reader.known.end(), key) != reader.known.end()) {
        continue;
      }
      if (v.is_number()) s.extra[key] = v.get<double>();
      if (v.is_string()) s.names[key] = v.get<std::string>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("not a run summary: ") + e.what());
  }
  return s;
}

std::string to_text(const Summary& s) {
  std::uint64_t faults = 0;
  for (const auto& [kind, n] : s.faults) faults += n;
  char buf[512];
  std::string out;
  // The headline says what happened; "held" only for a run that juggled to its end.
  const bool ended = s.end_reason != EndReason::kNone && s.end_reason != EndReason::kNoBall;
  const bool hold = s.run_mode == "hold", home = s.run_mode == "home";
  const char* verdict = faults > 0                                   ? "STOPPED on a fault"
                        : hold && s.interrupted                      ? "Interrupted; held still"
                        : hold                                       ? "Held still"
                        : s.end_reason == EndReason::kHomeNotReached ? "HOME NOT REACHED"
                        : s.end_reason == EndReason::kUnreachable
                            ? "UNREACHABLE ball (not juggled at)"
                        : home && s.interrupted               ? "Interrupted; not at home"
                        : home                                ? "At home"
                        : s.end_reason == EndReason::kDropped ? "DROPPED"
                        : s.end_reason == EndReason::kCarried ? "CARRIED (not juggling)"
                        : s.end_reason == EndReason::kStalled ? "STALLED (not juggling)"
                        : s.end_reason == EndReason::kNoBall  ? "NO BALL seen"
                        : s.interrupted && s.hits == 0        ? "Interrupted; not juggling yet"
                        : s.interrupted                       ? "Interrupted; juggling held"
                                                              : "Juggling held";
  std::snprintf(buf, sizeof buf,
                "%s after %.1f s %s (%.1f s wall, %.1fx real time), final mode %s\n", verdict,
                ended && faults == 0 ? s.time_to_end_s : s.sim_time_s,
                s.simulated_time ? "simulated" : "on the arm's clock", s.wall_time_s,
                s.real_time_factor, s.final_mode.c_str());
  out += buf;
  out += "  run mode " + s.run_mode + "; controller operation mode " + s.operation_mode + "\n";
  std::snprintf(buf, sizeof buf,
                "  end reason %s; longest contact %.3f s (limit %.2f s); lowest flight rise after "
                "10 s %.3f m (limit %.0f %% of the target apex)\n",
                to_string(s.end_reason), s.max_contact_s, kMaxContact_s, s.min_flight_rise_m,
                100.0 * kMinApexFraction);
  out += buf;
  if (!s.scored_from_truth) {
    out += "  scored from the estimate: deployment " + s.deployment +
           " has no ground truth (ball, hits and measured speed are the estimator's)\n";
  }
  std::snprintf(buf, sizeof buf, "  hits %llu", static_cast<unsigned long long>(s.hits));
  out += buf;
  if (s.apex_samples > 0) {
    std::snprintf(buf, sizeof buf,
                  "; apex %.3f +- %.3f m above the paddle's home (%zu flights after 10 s)\n",
                  s.apex_height_mean_m, s.apex_height_std_m, s.apex_samples);
  } else {
    std::snprintf(buf, sizeof buf, "; no flight after the first 10 s to score yet\n");
  }
  out += buf;
  // An online estimate: its value, whether it is still the prior, and how many it measured.
  auto estimate_line = [&](const std::string& key, const std::string& prefix, const char* format) {
    const auto value = s.extra.find(key);
    if (value == s.extra.end()) return;
    const auto measured = s.extra.find(prefix + "_measured");
    const auto online = s.extra.find(prefix + "_online");
    const bool is_online = online != s.extra.end() && online->second > 0.0;
    std::snprintf(buf, sizeof buf, format, value->second,
                  is_online ? "estimated online" : "the configured prior",
                  measured == s.extra.end() ? 0.0 : measured->second);
    out += buf;
  };
  estimate_line("estimator_restitution", "estimator_restitution",
                "  ball restitution %.3f (%s; %.0f bounces measured)\n");
  estimate_line("estimator_drag_per_m", "estimator_drag",
                "  ball drag estimate %.4f /m (%s; %.0f flights measured)\n");
  estimate_line("estimator_ball_radius_m", "estimator_radius",
                "  ball radius %.4f m (%s; %.0f bounces measured)\n");
  if (const auto a = s.extra.find("stroke_acceleration_capacity_mps2"); a != s.extra.end()) {
    const auto floor = s.extra.find("restitution_floor");
    std::snprintf(buf, sizeof buf,
                  "  stroke capacity at the home posture %.2f m/s^2: restitution floor %.3f "
                  "(docs/posture.md)\n",
                  a->second, floor == s.extra.end() ? 0.0 : floor->second);
    out += buf;
  }
  if (s.lateral_samples > 0) {
    std::snprintf(
        buf, sizeof buf,
        "  lateral distance from the axis at hits after 10 s: rms %.4f m, max %.4f m (%zu hits)\n",
        s.lateral_rms_m, s.lateral_max_m, s.lateral_samples);
    out += buf;
  }
  std::snprintf(buf, sizeof buf,
                "  joint speed peak %.0f %% of its limit (commanded), %.0f %% (measured); %llu "
                "limit violations\n",
                100.0 * s.max_joint_velocity_ratio, 100.0 * s.max_measured_joint_velocity_ratio,
                static_cast<unsigned long long>(s.limit_violations));
  out += buf;
  std::snprintf(
      buf, sizeof buf,
      "  core step %.2f us median, %.2f us p99, %.2f us max; %llu heap allocations in the loop "
      "(%llu in the plant, apart); %llu faults\n",
      s.core_step_ns_median * 1e-3, s.core_step_ns_p99 * 1e-3, s.core_step_ns_max * 1e-3,
      static_cast<unsigned long long>(s.rt_heap_allocations),
      static_cast<unsigned long long>(s.plant_heap_allocations),
      static_cast<unsigned long long>(faults));
  out += buf;
  for (const auto& [kind, n] : s.faults) {
    if (n > 0) out += "  fault " + kind + ": " + std::to_string(n) + "\n";
  }
  // The drivers' link figures (deployments with an FRI arm and a DDS ball source).
  const auto figure = [&s](const char* key) {
    const auto it = s.extra.find(key);
    return it == s.extra.end() ? std::nan("") : it->second;
  };
  if (s.extra.count("fri_round_trip_median_us") > 0) {
    std::snprintf(buf, sizeof buf,
                  "  FRI round trip %.0f us median, %.0f us p99, %.0f us max; answers late %.0f, "
                  "missed %.0f\n",
                  figure("fri_round_trip_median_us"), figure("fri_round_trip_p99_us"),
                  figure("fri_round_trip_max_us"), figure("fri_answers_late"),
                  figure("fri_answers_missed"));
    out += buf;
    std::string rejected;
    const std::string prefix = "fri_rejected_";
    for (const auto& [key, n] : s.extra) {
      if (key.rfind(prefix, 0) == 0 && n > 0) {
        rejected += (rejected.empty() ? "" : ", ") + key.substr(prefix.size()) + " " +
                    std::to_string(static_cast<unsigned long long>(n));
      }
    }
    out +=
        "  FRI datagrams rejected: " + (rejected.empty() ? std::string("none") : rejected) + "\n";
  }
  const auto policy = s.names.find("realtime_policy");
  if (!s.simulated_time && policy != s.names.end()) {  // ignored in simulated time
    const auto mode = s.names.find("realtime_mode");
    std::snprintf(buf, sizeof buf, "  real time (%s): %s priority %.0f, CPU %s, memory %s\n",
                  mode == s.names.end() ? "?" : mode->second.c_str(), policy->second.c_str(),
                  figure("realtime_priority"),
                  figure("realtime_cpu") >= 0.0
                      ? std::to_string(static_cast<int>(figure("realtime_cpu"))).c_str()
                      : "not pinned",
                  figure("realtime_memory_locked") > 0.0 ? "locked" : "not locked");
    out += buf;
  }
  if (s.extra.count("loop_wake_median_us") > 0) {
    std::snprintf(
        buf, sizeof buf,
        "  loop: wake-up %.0f/%.0f/%.0f us, busy %.0f/%.0f/%.0f us, answer "
        "%.0f/%.0f/%.0f us (median/p99/max from the state's arrival); %.0f of %.0f "
        "answers missed the period\n",
        figure("loop_wake_median_us"), figure("loop_wake_p99_us"), figure("loop_wake_max_us"),
        figure("loop_busy_median_us"), figure("loop_busy_p99_us"), figure("loop_busy_max_us"),
        figure("loop_answer_median_us"), figure("loop_answer_p99_us"), figure("loop_answer_max_us"),
        figure("loop_answers_missed_period"), figure("loop_timed_cycles"));
    out += buf;
  }
  if (const auto file = s.names.find("flight_recorder_file");
      file != s.names.end() && !file->second.empty()) {
    out += "  flight recorder: " + file->second + "\n";
  }
  if (s.extra.count("ball_sample_age_median_us") > 0) {
    std::snprintf(buf, sizeof buf,
                  "  ball samples: age at receipt %.0f us median, %.0f us p99; %.0f accepted\n",
                  figure("ball_sample_age_median_us"), figure("ball_sample_age_p99_us"),
                  figure("ball_samples_accepted"));
    out += buf;
  }
  return out;
}

const core::Vec7& StampedJointSpeed::update(std::int64_t stamp_ns, const core::Vec7& q) noexcept {
  if (have_prev_ && stamp_ns == stamp_prev_ns_) return qd_;  // the same state again
  const double dt_s = static_cast<double>(stamp_ns - stamp_prev_ns_) * 1e-9;
  if (have_prev_ && dt_s >= 0.5 * period_s_) qd_ = (q - q_prev_) / dt_s;
  q_prev_ = q;
  stamp_prev_ns_ = stamp_ns;
  have_prev_ = true;
  return qd_;
}

}  // namespace juggler::app
