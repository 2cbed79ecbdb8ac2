#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

#include "juggler/posture/posture.hpp"

namespace juggler::posture {
namespace {

constexpr int kN = core::kJoints;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

/// A link as a capsule: the segment between two points and a radius.
struct Capsule {
  core::Vec3 a, b;
  double radius_m;
};

double point_segment_distance(const core::Vec3& p, const core::Vec3& a, const core::Vec3& b) {
  const core::Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

double segment_distance(const Capsule& s, const Capsule& u) {
  // Sampled: fine enough for a posture check at centimetre clearances.
  double d = 1e9;
  for (int i = 0; i <= 20; ++i) {
    const core::Vec3 p = s.a + (s.b - s.a) * (i / 20.0);
    d = std::min(d, point_segment_distance(p, u.a, u.b));
  }
  return d;
}

/// The arm as four capsules (the shoulder column from the base to A2, the upper arm A2-A4, the
/// forearm A4-A6, the wrist A6 to the flange), radii from the iiwa's outer diameters, and the
/// paddle disk as points on it.
struct Body {
  std::array<Capsule, 4> links;
  std::vector<core::Vec3> disk;
  core::Vec3 disk_centre, disk_normal;
};

Body body_at(const core::RobotModel& model, const core::Kinematics& kin, const Vec7& q) {
  std::array<core::Vec3, kN + 1> P{};
  for (int i = 0; i <= kN; ++i) P[static_cast<std::size_t>(i)] = kin.link_pose(q, i).translation();
  const Eigen::Isometry3d T7 = kin.link_pose(q, kN);
  const core::Vec3 flange = T7 * core::Vec3(0.0, 0.0, model.flange_offset_m);
  Body out;
  out.links = {Capsule{P[0], P[2], 0.08}, Capsule{P[2], P[4], 0.07}, Capsule{P[4], P[6], 0.065},
               Capsule{P[6], flange, 0.055}};
  const Eigen::Isometry3d W_T_paddle = T7 * model.paddle.L7_T_paddle;
  out.disk_centre = W_T_paddle.translation();
  out.disk_normal = W_T_paddle.linear().col(2);
  const double r = model.paddle.radius_m;
  out.disk.push_back(out.disk_centre);
  for (int k = 0; k < 16; ++k) {
    const double phi = 2.0 * kPi * k / 16.0;
    for (const double f : {0.5, 1.0}) {
      out.disk.push_back(W_T_paddle *
                         core::Vec3(f * r * std::cos(phi), f * r * std::sin(phi), 0.0));
    }
  }
  return out;
}

/// Why the body at `q` is out, or "".
std::string clash(const Body& body, const SearchOptions& o) {
  const auto& L = body.links;
  for (std::size_t i = 1; i < L.size(); ++i) {
    for (const core::Vec3& p : {L[i].a, L[i].b}) {
      if (p.z() - L[i].radius_m < o.table_z_m + o.clearance_m) return "a link near the table";
    }
  }
  for (const core::Vec3& p : body.disk) {
    if (p.z() < o.table_z_m + o.clearance_m) return "the paddle near the table";
  }
  // Links that are not neighbours.
  const std::array<std::pair<std::size_t, std::size_t>, 3> pairs{{{0, 2}, {0, 3}, {1, 3}}};
  for (const auto& [i, j] : pairs) {
    if (segment_distance(L[i], L[j]) < L[i].radius_m + L[j].radius_m + o.clearance_m) {
      return "links " + std::to_string(i) + " and " + std::to_string(j) + " touch";
    }
  }
  for (std::size_t i = 0; i < 3; ++i) {
    for (const core::Vec3& p : body.disk) {
      if (point_segment_distance(p, L[i].a, L[i].b) < L[i].radius_m + o.clearance_m) {
        return "the paddle touches a link";
      }
    }
  }
  // The ball's path: nothing of the arm above the paddle within its radius (plus a ball).
  const double reach = body.disk.size() > 1 ? (body.disk.back() - body.disk_centre).norm() : 0.0;
  for (const Capsule& c : L) {
    for (int k = 0; k <= 10; ++k) {
      const core::Vec3 p = c.a + (c.b - c.a) * (k / 10.0);
      const double horizontal = (p - body.disk_centre).head<2>().norm();
      if (horizontal < reach + o.ball_radius_m + c.radius_m + o.clearance_m &&
          p.z() + c.radius_m > body.disk_centre.z() + 2.0 * o.ball_radius_m + o.clearance_m) {
        return "the arm above the paddle";
      }
    }
  }
  return {};
}

std::string outside_margins(const core::RobotModel& model, const Vec7& q, double margin) {
  for (int j = 0; j < kN; ++j) {
    const core::Joint& joint = model.joints[static_cast<std::size_t>(j)];
    if (q[j] < joint.q_min_rad + margin || q[j] > joint.q_max_rad - margin) {
      return "A" + std::to_string(j + 1) + " within the margin of its limit";
    }
  }
  return {};
}

double flight_time_s(const SearchOptions& o) {
  return 2.0 * std::sqrt(2.0 * o.apex_m / o.capacity.gravity_mps2);
}

}  // namespace

std::optional<Vec7> project(const core::RobotModel& model, const core::Kinematics& kin,
                            const Vec7& q_seed, const Eigen::Vector2d& xy_m,
                            std::optional<double> z_m) {
  (void)model;
  Vec7 q = q_seed;
  core::PaddleKinematics pk;
  for (int iteration = 0; iteration < 200; ++iteration) {
    kin.paddle(q, pk);
    const core::Vec3 p = pk.W_T_paddle.translation();
    const core::Vec3 n = pk.W_T_paddle.linear().col(2);
    const core::Vec3 w = n.cross(core::Vec3::UnitZ());
    const double angle = std::atan2(w.norm(), n.z());
    const core::Vec3 omega =
        w.norm() > 1e-12 ? core::Vec3(w * (angle / w.norm()))
                         : core::Vec3(n.z() > 0 ? core::Vec3::Zero() : core::Vec3(kPi, 0, 0));
    Eigen::Matrix<double, 5, kN> J;
    Eigen::Matrix<double, 5, 1> e;
    J << pk.J.row(0), pk.J.row(1), pk.J.row(2), pk.J.row(3), pk.J.row(4);
    e << xy_m.x() - p.x(), xy_m.y() - p.y(), z_m ? *z_m - p.z() : 0.0, omega.x(), omega.y();
    if (!z_m) J.row(2).setZero();
    if (e.norm() < 1e-10) return q;
    const Eigen::Matrix<double, 5, 5> JJ =
        J * J.transpose() + 1e-8 * Eigen::Matrix<double, 5, 5>::Identity();
    Vec7 dq = J.transpose() * JJ.ldlt().solve(e);
    const double step = dq.cwiseAbs().maxCoeff();
    if (!std::isfinite(step)) return std::nullopt;
    if (step > 0.3) dq *= 0.3 / step;
    q += dq;
  }
  return std::nullopt;
}

Candidate figures(const core::RobotModel& model, const core::Kinematics& kin, const Vec7& q_rad,
                  const SearchOptions& o, std::array<Vec7, 2>* ends_out) {
  Candidate c;
  c.q_rad = q_rad;
  core::PaddleKinematics pk;
  kin.paddle(q_rad, pk);
  c.paddle_m = pk.W_T_paddle.translation();
  c.centre = vertical_capacity(model, kin, q_rad, o.capacity);
  if (!c.centre.feasible) {
    c.rejected = "gravity alone beyond a torque limit";
    return c;
  }
  const double T = flight_time_s(o);
  c.stroke_half_m = std::max(0.05, c.centre.a_mps2 * T * T / 64.0);
  c.a_mps2 = c.centre.a_mps2;
  for (int k = 0; k < 2; ++k) {
    const double dz = k == 0 ? -c.stroke_half_m : c.stroke_half_m;
    const std::optional<Vec7> end = project(model, kin, q_rad, o.axis_m, c.paddle_m.z() + dz);
    if (!end) {
      c.rejected = "a stroke end out of reach";
      return c;
    }
    if (ends_out != nullptr) (*ends_out)[static_cast<std::size_t>(k)] = *end;
    const Capacity at_end = vertical_capacity(model, kin, *end, o.capacity);
    if (!at_end.feasible) {
      c.rejected = "at a stroke end: gravity alone beyond a torque limit";
      return c;
    }
    c.a_mps2 = std::min(c.a_mps2, at_end.a_mps2);
  }
  c.velocity_needed_mps = c.a_mps2 * T / 4.0;
  CapacityOptions across = o.capacity;
  const Eigen::Vector2d radial = c.paddle_m.head<2>().normalized();
  across.task_direction << radial.x(), radial.y(), 0.0, 0.0, 0.0;
  const Capacity inward = vertical_capacity(model, kin, q_rad, across);
  c.inward_mps2 = inward.feasible ? inward.a_mps2 : 0.0;
  return c;
}

double earliest_time_s(double distance, double qd_max, double qdd_max) {
  const double d = std::abs(distance);
  if (!(qd_max > 0.0) || !(qdd_max > 0.0)) return d > 0.0 ? HUGE_VAL : 0.0;
  // Accelerating all the way covers qd_max^2 / (2 qdd_max) before the speed limit.
  if (d <= qd_max * qd_max / (2.0 * qdd_max)) return std::sqrt(2.0 * d / qdd_max);
  return d / qd_max + qd_max / (2.0 * qdd_max);
}

std::optional<Arrival> earliest_posture(const core::RobotModel& model, const core::Kinematics& kin,
                                        const Vec7& q_from, const Eigen::Vector2d& xy_m, double z_m,
                                        double margin_rad, int seeds, std::uint64_t rng_seed) {
  std::mt19937_64 rng(rng_seed);
  std::uniform_real_distribution<double> spread(0.0, 1.5);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::optional<Arrival> best;
  for (int s = 0; s < seeds; ++s) {
    Vec7 seed = q_from;
    if (s > 0) {
      const double scale = spread(rng);
      for (int i = 0; i < kN; ++i) seed[i] += scale * unit(rng);
    }
    const std::optional<Vec7> q = project(model, kin, seed, xy_m, z_m);
    if (!q || !outside_margins(model, *q, margin_rad).empty()) continue;
    double t = 0.0;
    for (int i = 0; i < kN; ++i) {
      const core::Joint& j = model.joints[static_cast<std::size_t>(i)];
      t = std::max(t, earliest_time_s((*q)[i] - q_from[i], j.qd_max_rad_s, j.qdd_max_rad_s2));
    }
    if (!best || t < best->time_s) best = Arrival{*q, t};
  }
  return best;
}

Candidate evaluate(const core::RobotModel& model, const core::Kinematics& kin, const Vec7& q_rad,
                   const SearchOptions& o) {
  // The cheap checks first: the search meets far more postures than it keeps.
  Candidate early;
  early.q_rad = q_rad;
  core::PaddleKinematics pk;
  kin.paddle(q_rad, pk);
  early.paddle_m = pk.W_T_paddle.translation();
  if (early.paddle_m.z() < o.min_height_m || early.paddle_m.z() > o.max_height_m) {
    early.rejected = "the paddle outside the height range";
    return early;
  }
  if (early.rejected = outside_margins(model, q_rad, o.joint_margin_rad); !early.rejected.empty()) {
    return early;
  }
  if (early.rejected = clash(body_at(model, kin, q_rad), o); !early.rejected.empty()) return early;
  std::array<Vec7, 2> ends{};
  Candidate c = figures(model, kin, q_rad, o, &ends);
  if (!c.rejected.empty()) return c;
  if (c.centre.velocity_mps < c.velocity_needed_mps) {
    c.rejected = "the joint speeds cannot reach the stroke's speed";
    return c;
  }
  if (c.inward_mps2 < o.min_inward_mps2) {
    c.rejected = "too little horizontal acceleration toward the base";
    return c;
  }
  for (const Vec7& end : ends) {
    std::string why = outside_margins(model, end, o.joint_margin_rad);
    if (why.empty()) why = clash(body_at(model, kin, end), o);
    if (!why.empty()) {
      c.rejected = "at a stroke end: " + why;
      break;
    }
  }
  return c;
}

SearchResult search(const core::RobotModel& model, const SearchOptions& o) {
  const core::Kinematics kin(model);
  SearchResult out;
  std::vector<Candidate> found;
  const double a1 = std::atan2(o.axis_m.y(), o.axis_m.x());
  for (int q2 = -100; q2 <= 110; q2 += 10) {
    for (int q3 = -120; q3 <= 120; q3 += 60) {
      for (int q4 = -110; q4 <= 110; q4 += 10) {
        for (int q5 = -120; q5 <= 120; q5 += 60) {
          ++out.seeds;
          Vec7 seed;
          seed << a1, q2 * kDeg, q3 * kDeg, q4 * kDeg, q5 * kDeg, -(q2 + q4) * kDeg, 0.0;
          const std::optional<Vec7> q = project(model, kin, seed, o.axis_m, std::nullopt);
          if (!q) continue;
          ++out.on_task;
          Candidate c = evaluate(model, kin, *q, o);
          if (!c.rejected.empty()) continue;
          ++out.admissible;
          found.push_back(std::move(c));
        }
      }
    }
  }
  const auto better = [](const Candidate& x, const Candidate& y) { return x.a_mps2 > y.a_mps2; };
  const auto distinct = [](const std::vector<Candidate>& kept, const Candidate& c) {
    return std::none_of(kept.begin(), kept.end(), [&](const Candidate& k) {
      return (k.q_rad - c.q_rad).cwiseAbs().maxCoeff() < 0.15;
    });
  };
  std::sort(found.begin(), found.end(), better);
  // Refine the best distinct ones: a pattern search over the joints, each step pulled back onto
  // the task, kept when it stays admissible and raises the stroke's capacity.
  std::vector<Candidate> refined;
  for (const Candidate& start : found) {
    if (static_cast<int>(refined.size()) >= o.refine) break;
    if (!distinct(refined, start)) continue;
    Candidate best = start;
    for (const double step : {0.2, 0.1, 0.05, 0.02, 0.01, 0.005}) {
      for (bool improved = true; improved;) {
        improved = false;
        for (int j = 0; j < kN; ++j) {
          for (const double sign : {1.0, -1.0}) {
            Vec7 seed = best.q_rad;
            seed[j] += sign * step;
            const std::optional<Vec7> q = project(model, kin, seed, o.axis_m, std::nullopt);
            if (!q) continue;
            Candidate c = evaluate(model, kin, *q, o);
            if (c.rejected.empty() && c.a_mps2 > best.a_mps2 + 1e-6) {
              best = std::move(c);
              improved = true;
            }
          }
        }
      }
    }
    refined.push_back(std::move(best));
  }
  found.insert(found.end(), refined.begin(), refined.end());
  std::sort(found.begin(), found.end(), better);
  for (const Candidate& c : found) {
    if (static_cast<int>(out.best.size()) >= o.table) break;
    if (distinct(out.best, c)) out.best.push_back(c);
  }
  return out;
}

std::string format_table(const std::vector<Candidate>& rows, double gravity_mps2) {
  std::ostringstream s;
  s << "| # | A1..A7 (deg) | paddle x, y, z (m) | a (m/s^2) | binding | restitution floor | "
       "speed capacity / needed (m/s) | effective vertical mass (kg) | pinv / weighted pinv "
       "(m/s^2) | toward the base (m/s^2) |\n"
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  char buf[512];
  int rank = 0;
  for (const Candidate& c : rows) {
    std::string q;
    for (int j = 0; j < kN; ++j) {
      std::snprintf(buf, sizeof buf, "%s%.1f", j ? " " : "", c.q_rad[j] / kDeg);
      q += buf;
    }
    std::snprintf(
        buf, sizeof buf,
        "| %d | %s | %.3f, %.3f, %.3f | %.2f | %s | %.3f | %.2f / %.2f | %.2f | %.2f / %.2f | %.2f "
        "|\n",
        ++rank, q.c_str(), c.paddle_m.x(), c.paddle_m.y(), c.paddle_m.z(), c.a_mps2,
        c.centre.binding.c_str(), restitution_floor(c.a_mps2, gravity_mps2), c.centre.velocity_mps,
        c.velocity_needed_mps, c.centre.effective_mass_kg, c.centre.minimum_norm_mps2,
        c.centre.limit_weighted_mps2, c.inward_mps2);
    s << buf;
  }
  return s.str();
}

std::string with_home_pose(const std::string& text, const Vec7& q_rad, const std::string& comment) {
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  const auto home = std::find_if(lines.begin(), lines.end(), [](const std::string& l) {
    return l.rfind("home_q_rad:", 0) == 0;
  });
  if (home == lines.end()) throw std::runtime_error("no home_q_rad: line");
  auto first = home;
  while (first != lines.begin() && (first - 1)->rfind('#', 0) == 0) --first;
  std::string value = "home_q_rad: [";
  char buf[64];
  for (int j = 0; j < kN; ++j) {
    std::snprintf(buf, sizeof buf, "%s%.17g", j ? ", " : "", q_rad[j]);
    value += buf;
  }
  value += "]";
  std::vector<std::string> block;
  std::istringstream c(comment);
  for (std::string line; std::getline(c, line);) block.push_back("# " + line);
  block.push_back(value);
  const auto at = lines.erase(first, home + 1);
  lines.insert(at, block.begin(), block.end());
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

}  // namespace juggler::posture
