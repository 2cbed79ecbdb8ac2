#include "juggler/episodes/spec.hpp"

#include <filesystem>
#include <string>
#include <vector>

#include "juggler/cfg/tree.hpp"
#include "juggler/episodes/draws.hpp"

namespace juggler::episodes {
namespace {

namespace fs = std::filesystem;
using cfg::Map;
using cfg::Presence;
using cfg::Tree;

// A parameter: a number (fixed) or [lo, hi] (uniform), each inside `allowed`.
void read_range(Map& m, std::string_view key, DrawRange& out, const cfg::Range& allowed) {
  const Tree* value = m.take(key, Presence::kOptional);
  if (value == nullptr) return;
  const std::string path = m.path_of(key);
  if (value->kind == Tree::Kind::kList) {
    const std::vector<Tree>& items = cfg::expect_list(*value, path, 2, "numbers [lo, hi]");
    cfg::convert(items[0], path + "[0]", out.lo, allowed);
    cfg::convert(items[1], path + "[1]", out.hi, allowed);
    if (out.hi < out.lo) {
      cfg::fail(value->origin, path,
                "expected [lo, hi] with lo <= hi, got [" + cfg::number_text(out.lo) + ", " +
                    cfg::number_text(out.hi) + "]");
    }
  } else {
    cfg::convert(*value, path, out.lo, allowed);
    out.hi = out.lo;
  }
  out.set = true;
}

// A `set:` entry and the draws must not both write a key: the drawn values are the campaign's
// point (its table shows them), and before this refusal the check before the run let the draw
// win while the episode's command line let `set:` win. The drawn keys are those draw_episode
// writes, the same for every episode of the campaign.
void refuse_sets_of_drawn_keys(const CampaignSpec& spec, const std::vector<cfg::Origin>& origins) {
  const Episode drawn = draw_episode(spec, 0, 0.0, 0.0);
  for (std::size_t i = 0; i < spec.sets.size(); ++i) {
    const std::string& kv = spec.sets[i];
    const std::string key = kv.substr(0, kv.find('='));
    const std::string path = "set[" + std::to_string(i) + "]";
    if (key == "seed") {
      cfg::fail(origins[i], path,
                "expected a key the episodes do not draw, got " + kv +
                    " (each episode's seed is drawn from the campaign's `seed`)");
    }
    for (const auto& [drawn_key, value] : drawn.sets) {
      const bool same = key == drawn_key;
      const bool holds = drawn_key.rfind(key + ".", 0) == 0;  // `set: sim.ball={...}`
      const bool inside = key.rfind(drawn_key + ".", 0) == 0;
      if (same || holds || inside) {
        cfg::fail(origins[i], path,
                  "expected a key the episodes do not draw, got " + kv + " (draw: sets " +
                      drawn_key + " per episode; drop one of the two)");
      }
    }
  }
}

}  // namespace

CampaignSpec load_campaign(const std::string& file) {
  CampaignSpec spec;
  spec.file = file;
  const Tree root = cfg::read_yaml(file, cfg::Origin{file, 0}, "campaign");
  Map m(root, "");
  m.required("name", spec.name);
  std::string config;
  m.required("config", config);
  const fs::path config_path = fs::path(file).parent_path() / config;
  spec.config_file = fs::weakly_canonical(config_path).string();
  m.required("episodes", spec.episodes, cfg::closed(1, 1e7));
  m.required("seed", spec.seed, cfg::kNonNegative);
  m.optional("duration_s", spec.duration_s, cfg::up_to(1e6));
  if (const Tree* sets = m.take("set", Presence::kOptional)) {
    if (sets->kind != Tree::Kind::kList) {
      cfg::fail(sets->origin, m.path_of("set"), "expected a list of KEY=VALUE strings");
    }
    for (std::size_t i = 0; i < sets->items.size(); ++i) {
      std::string kv;
      cfg::convert(sets->items[i], m.path_of("set") + "[" + std::to_string(i) + "]", kv);
      if (kv.find('=') == std::string::npos || kv.front() == '=') {
        cfg::fail(sets->items[i].origin, m.path_of("set") + "[" + std::to_string(i) + "]",
                  "expected KEY=VALUE, got " + kv);
      }
      spec.sets.push_back(kv);
      spec.set_origins.push_back(sets->items[i].origin);
    }
  }
  m.section("draw", [&](Map& d) {
    if (const Tree* c = d.take("start_center_m", Presence::kOptional)) {
      Eigen::Vector2d xy;
      cfg::convert(*c, d.path_of("start_center_m"), xy, cfg::closed(-5.0, 5.0));
      spec.has_start_center = true;
      spec.start_center_x_m = xy.x();
      spec.start_center_y_m = xy.y();
    }
    read_range(d, "start_radius_m", spec.start_radius_m, cfg::closed(0.0, 2.0));
    read_range(d, "start_height_m", spec.start_height_m, cfg::closed(0.0, 5.0));
    read_range(d, "start_speed_xy_mps", spec.start_speed_xy_mps, cfg::closed(0.0, 10.0));
    read_range(d, "start_velocity_z_mps", spec.start_velocity_z_mps, cfg::closed(-10.0, 10.0));
    if (const Tree* balls = d.take("balls", Presence::kOptional)) {
      if (balls->kind != Tree::Kind::kList || balls->items.empty()) {
        cfg::fail(balls->origin, d.path_of("balls"),
                  "expected a list of {name, mass_kg, radius_m}, got " + cfg::describe(*balls));
      }
      for (std::size_t i = 0; i < balls->items.size(); ++i) {
        const Tree& item = balls->items[i];
        const std::string path = d.path_of("balls") + "[" + std::to_string(i) + "]";
        if (item.kind != Tree::Kind::kMap) {
          cfg::fail(item.origin, path,
                    "expected a map {name, mass_kg, radius_m}, got " + cfg::describe(item));
        }
        Map b(item, path);
        BallKind kind;
        b.required("name", kind.name);
        b.required("mass_kg", kind.mass_kg, cfg::closed(0.0005, 1.0));
        b.required("radius_m", kind.radius_m, cfg::closed(0.005, 0.2));
        b.done();
        spec.balls.push_back(kind);
      }
    }
    read_range(d, "restitution", spec.restitution, cfg::kFraction);
    read_range(d, "drag_coefficient", spec.drag_coefficient, cfg::closed(0.0, 2.0));
    read_range(d, "camera_rate_hz", spec.camera_rate_hz, cfg::closed(1.0, 2000.0));
    read_range(d, "camera_latency_s", spec.camera_latency_s, cfg::closed(0.0, 0.5));
    read_range(d, "camera_noise_m", spec.camera_noise_m, cfg::closed(0.0, 0.1));
    read_range(d, "camera_dropout_probability", spec.camera_dropout_probability, cfg::kProbability);
    if (const Tree* robots = d.take("robots", Presence::kOptional)) {
      if (robots->kind != Tree::Kind::kList || robots->items.empty()) {
        cfg::fail(robots->origin, d.path_of("robots"),
                  "expected a list of robot models, got " + cfg::describe(*robots));
      }
      for (std::size_t i = 0; i < robots->items.size(); ++i) {
        std::string model;
        cfg::convert(robots->items[i], d.path_of("robots") + "[" + std::to_string(i) + "]", model);
        spec.robots.push_back(model);
      }
    }
  });
  m.done();
  refuse_sets_of_drawn_keys(spec, spec.set_origins);
  return spec;
}

}  // namespace juggler::episodes
