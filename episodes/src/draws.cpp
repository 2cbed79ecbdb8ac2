#include "juggler/episodes/draws.hpp"

#include <random>
#include <string>
#include <vector>

#include "juggler/episodes/fmt.hpp"

namespace juggler::episodes {
namespace {

// splitmix64: decorrelates (seed, index) into the state of one episode's generator.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from the generator's bits (portable, unlike std::uniform_real_distribution).
double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

double draw(const DrawRange& r, double u) { return r.lo + u * (r.hi - r.lo); }

std::string quote_shell(const std::string& s) {
  if (s.find_first_of(" []',\"$*?") == std::string::npos) return s;
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

}  // namespace

Episode draw_episode(const CampaignSpec& spec, std::uint64_t index, double axis_x, double axis_y) {
  std::mt19937_64 g(mix(mix(spec.seed) ^ index));
  std::array<double, 16> u{};
  for (double& x : u) x = unit(g);  // a fixed sequence: each parameter has its own draw
  Episode e;
  e.index = index;
  e.seed = g() % 1000000007ULL;
  auto set = [&](const std::string& key, const std::string& value) {
    e.sets.emplace_back(key, value);
  };
  if (!spec.robots.empty()) {
    const auto k =
        std::min(spec.robots.size() - 1,
                 static_cast<std::size_t>(u[0] * static_cast<double>(spec.robots.size())));
    set("robot.model", spec.robots[k]);
  }
  if (spec.start_radius_m.set || spec.start_height_m.set) {
    // Uniform over the annulus's area.
    const double r0 = spec.start_radius_m.lo, r1 = spec.start_radius_m.hi;
    const double r = std::sqrt(r0 * r0 + u[1] * (r1 * r1 - r0 * r0));
    const double phi = 2.0 * 3.14159265358979323846 * u[2];
    const double z = spec.start_height_m.set ? draw(spec.start_height_m, u[3]) : 1.0;
    set("sim.ball.start_position", std::string("[") + fmt(axis_x + r * std::cos(phi)) + "," +
                                       fmt(axis_y + r * std::sin(phi)) + "," + fmt(z) + "]");
  }
  if (spec.start_speed_xy_mps.set || spec.start_velocity_z_mps.set) {
    const double v = spec.start_speed_xy_mps.set ? draw(spec.start_speed_xy_mps, u[4]) : 0.0;
    const double psi = 2.0 * 3.14159265358979323846 * u[5];
    const double vz = spec.start_velocity_z_mps.set ? draw(spec.start_velocity_z_mps, u[6]) : 0.0;
    set("sim.ball.start_velocity", std::string("[") + fmt(v * std::cos(psi)) + "," +
                                       fmt(v * std::sin(psi)) + "," + fmt(vz) + "]");
  }
  if (!spec.balls.empty()) {
    const auto k =
        std::min(spec.balls.size() - 1,
                 static_cast<std::size_t>(u[7] * static_cast<double>(spec.balls.size())));
    set("sim.ball.mass_kg", fmt(spec.balls[k].mass_kg));
    set("sim.ball.radius_m", fmt(spec.balls[k].radius_m));
  }
  if (spec.restitution.set) set("sim.ball.restitution", fmt(draw(spec.restitution, u[8])));
  if (spec.drag_coefficient.set) {
    set("sim.ball.drag_coefficient", fmt(draw(spec.drag_coefficient, u[9])));
  }
  if (spec.camera_rate_hz.set) set("sim.camera.rate_hz", fmt(draw(spec.camera_rate_hz, u[10])));
  if (spec.camera_latency_s.set) {
    set("sim.camera.latency_s", fmt(draw(spec.camera_latency_s, u[11])));
  }
  if (spec.camera_noise_m.set) set("sim.camera.noise_m", fmt(draw(spec.camera_noise_m, u[12])));
  if (spec.camera_dropout_probability.set) {
    set("sim.camera.dropout_probability", fmt(draw(spec.camera_dropout_probability, u[13])));
  }
  return e;
}

std::string shell_line(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';  // (not " " + ...: GCC 12's -Wrestrict misfires on that at -O3)
    line += quote_shell(a);
  }
  return line;
}

std::vector<std::string> episode_overrides(const Episode& e,
                                           const std::vector<std::string>& extra_sets) {
  std::vector<std::string> sets;
  for (const auto& [k, v] : e.sets) sets.push_back(k + "=" + v);
  sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
  return sets;
}

std::vector<std::string> episode_argv(const std::string& exe, const std::string& config_file,
                                      double duration_s, const Episode& e,
                                      const std::vector<std::string>& extra_sets,
                                      const std::string& data_dir) {
  std::vector<std::string> a{exe,
                             "--config",
                             config_file,
                             "--duration",
                             fmt(duration_s),
                             "--seed",
                             std::to_string(e.seed)};
  for (const std::string& set : episode_overrides(e, extra_sets)) {
    a.push_back("--set");
    a.push_back(set);
  }
  if (!data_dir.empty()) {
    a.push_back("--data-dir");
    a.push_back(data_dir);
  }
  return a;
}

}  // namespace juggler::episodes
