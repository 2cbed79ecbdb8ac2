#include "mjcf.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <sstream>

#include "../plant_engine.hpp"
#include "juggler/sim/contact.hpp"

namespace juggler::sim::mujoco {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Numbers as MuJoCo reads them back exactly (17 significant digits).
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

std::string quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

/// The document, one element per line, each line remembering the config key it came from.
class Writer {
 public:
  void line(int depth, const std::string& text, const std::string& key) {
    out_ << std::string(static_cast<std::size_t>(2 * depth), ' ') << text << '\n';
    line_keys_.push_back(key);
  }
  [[nodiscard]] std::string str() const { return out_.str(); }
  [[nodiscard]] const std::vector<std::string>& line_keys() const { return line_keys_; }

 private:
  std::ostringstream out_;
  std::vector<std::string> line_keys_;
};

const std::string kEngineKey = "sim.engine";
const std::string kBallKey = "sim.ball";
const std::string kContactKey = "sim.ball.restitution";

std::string link_key(std::size_t j) {
  return "robot.model (joint " + joint_name(j) + " and its link)";
}

}  // namespace

std::string joint_name(std::size_t i) {
  std::string name =
      std::to_string(i + 1);  // (not "A" + ...: GCC 12's -Wrestrict misfires on that)
  name.insert(name.begin(), 'A');
  return name;
}

ContactModel contact_model(const Scenario& scenario) noexcept {
  ContactModel c;
  c.stiffness_per_kg = scenario.plant.contact_stiffness_npm / scenario.ball.mass_kg;
  c.damping_ratio = damping_ratio_for_restitution(scenario.ball.restitution);
  c.damping_per_kg = 2.0 * c.damping_ratio * std::sqrt(c.stiffness_per_kg);
  c.half_period_s = kPi / std::sqrt(c.stiffness_per_kg);
  return c;
}

Mjcf generate(const core::RobotModel& model, const Scenario& scenario, double timestep_s) {
  Writer w;
  const ContactModel contact = contact_model(scenario);
  w.line(0, "<mujoco model=\"juggler-" + model.name + "\">", kEngineKey);
  // Inertias are given, never inferred from geoms; an inertia that breaks the triangle
  // inequality is an error, not silently "balanced".
  w.line(1, "<compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"false\"/>",
         kEngineKey);
  // Euler: semi-implicit, the one integrator that lets the servo torque be computed from the
  // state between mj_step1 and mj_step2. One frictionless contact: the Newton solver settles it
  // in one or two iterations.
  w.line(1,
         "<option timestep=\"" + num(timestep_s) + "\" gravity=\"0 0 " + num(-kGravity_mps2) +
             "\" integrator=\"Euler\" solver=\"Newton\" iterations=\"50\" tolerance=\"1e-12\" "
             "mpr_tolerance=\"1e-12\" mpr_iterations=\"200\" "
             "jacobian=\"dense\">",
         kEngineKey);
  w.line(2,
         "<flag equality=\"disable\" frictionloss=\"disable\" passive=\"disable\" "
         "actuation=\"disable\" clampctrl=\"disable\" sensor=\"disable\"/>",
         kEngineKey);
  w.line(1, "</option>", kEngineKey);
  w.line(1, "<size njmax=\"32\" nconmax=\"8\"/>", kEngineKey);
  w.line(1, "<worldbody>", kEngineKey);
  int depth = 2;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    const core::Joint& joint = model.joints[j];
    const std::string key = link_key(j);
    const LumpedLink link = link_mass_properties(model, j);
    // MuJoCo takes the inertia about the centre of mass.
    const Eigen::Vector3d& c = link.com_m;
    const Eigen::Matrix3d I_c =
        link.inertia_origin_kgm2 -
        link.mass_kg * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    w.line(depth,
           "<body name=\"" + joint_name(j) + "\" pos=\"" + vec(joint.origin_xyz_m) + "\" quat=\"" +
               quat(core::rpy_to_matrix(joint.origin_rpy_rad)) + "\">",
           key);
    const double armature = scenario.plant.armature ? joint.armature_kgm2 : 0.0;
    w.line(depth + 1,
           "<joint name=\"" + joint_name(j) + "\" type=\"hinge\" axis=\"" +
               vec(joint.axis.normalized()) + "\" limited=\"true\" range=\"" +
               num(joint.q_min_rad) + " " + num(joint.q_max_rad) + "\" armature=\"" +
               num(armature) + "\"/>",
           key);
    w.line(depth + 1,
           "<inertial pos=\"" + vec(c) + "\" mass=\"" + num(link.mass_kg) + "\" fullinertia=\"" +
               num(I_c(0, 0)) + " " + num(I_c(1, 1)) + " " + num(I_c(2, 2)) + " " + num(I_c(0, 1)) +
               " " + num(I_c(0, 2)) + " " + num(I_c(1, 2)) + "\"/>",
           key);
    ++depth;
  }
  const core::Paddle& paddle = model.paddle;
  const std::string paddle_pose = "pos=\"" + vec(paddle.L7_T_paddle.translation()) + "\" quat=\"" +
                                  quat(paddle.L7_T_paddle.linear()) + "\"";
  w.line(depth, "<site name=\"" + std::string(kPaddleSite) + "\" " + paddle_pose + "/>",
         "robot.model (paddle)");
  // Its mass and inertia are in link 7's inertial above; the geom is for contact only.
  w.line(depth,
         "<geom name=\"paddle\" type=\"cylinder\" size=\"" + num(paddle.radius_m) + " " +
             num(0.5 * paddle.thickness_m) + "\" " + paddle_pose +
             " contype=\"0\" conaffinity=\"0\"/>",
         "robot.model (paddle)");
  for (std::size_t j = 0; j < kArmJoints; ++j)
    w.line(--depth, "</body>", link_key(kArmJoints - 1 - j));

  // The ball on three slide joints: frictionless contact through its centre and drag never spin
  // it (as the Simbody plant's translation-only body).
  const BallParams& b = scenario.ball;
  const double I_ball = 0.4 * b.mass_kg * b.radius_m * b.radius_m;
  w.line(2, "<body name=\"" + std::string(kBallBody) + "\">", kBallKey);
  for (int axis = 0; axis < 3; ++axis) {
    w.line(3,
           "<joint name=\"" + std::string(kBallJoints[axis]) + "\" type=\"slide\" axis=\"" +
               std::string(axis == 0   ? "1 0 0"
                           : axis == 1 ? "0 1 0"
                                       : "0 0 1") +
               "\" limited=\"false\"/>",
           kBallKey);
  }
  w.line(3,
         "<inertial pos=\"0 0 0\" mass=\"" + num(b.mass_kg) + "\" diaginertia=\"" + num(I_ball) +
             " " + num(I_ball) + " " + num(I_ball) + "\"/>",
         kBallKey);
  w.line(3,
         "<geom name=\"ball\" type=\"sphere\" size=\"" + num(b.radius_m) +
             "\" contype=\"0\" conaffinity=\"0\"/>",
         kBallKey);
  w.line(2, "</body>", kBallKey);
  w.line(1, "</worldbody>", kEngineKey);
  w.line(1, "<contact>", kContactKey);
  w.line(2,
         "<pair name=\"ball_paddle\" geom1=\"ball\" geom2=\"paddle\" condim=\"1\" margin=\"0\" "
         "gap=\"0\" solref=\"" +
             num(-contact.stiffness_per_kg) + " " + num(-contact.damping_per_kg) + "\" solimp=\"" +
             num(contact.impedance) + " " + num(contact.impedance) + " 0.001 0.5 2\"/>",
         kContactKey);
  w.line(1, "</contact>", kContactKey);
  w.line(0, "</mujoco>", kEngineKey);

  Mjcf out;
  out.xml = w.str();
  // Line -> key, as "line N" in MuJoCo's messages; and the named elements.
  for (std::size_t i = 0; i < w.line_keys().size(); ++i) {
    out.element_keys.emplace_back("line " + std::to_string(i + 1), w.line_keys()[i]);
  }
  for (std::size_t j = 0; j < kArmJoints; ++j)
    out.element_keys.emplace_back(joint_name(j), link_key(j));
  out.element_keys.emplace_back("paddle", "robot.model (paddle)");
  out.element_keys.emplace_back("ball", kBallKey);
  for (const char* name : kBallJoints) out.element_keys.emplace_back(name, kBallKey);
  out.element_keys.emplace_back("ball_paddle", kContactKey);
  return out;
}

namespace {

std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

/// The text after `marker` in `message` up to the first character not in a name ('' if absent).
std::string word_after(const std::string& message, const std::string& marker) {
  const std::size_t at = message.find(marker);
  if (at == std::string::npos) return {};
  std::size_t end = at + marker.size();
  while (end < message.size() &&
         (std::isalnum(static_cast<unsigned char>(message[end])) != 0 || message[end] == '_')) {
    ++end;
  }
  return message.substr(at + marker.size(), end - at - marker.size());
}

/// The config key behind the element a MuJoCo message names ("Element name 'A4'", "Object name =
/// A4") or the line it points at ("line 17", "line = 17"), else sim.engine. (Plain string search:
/// GCC 12's std::regex trips -Wmaybe-uninitialized under the sanitizers.)
std::string blamed_key(const Mjcf& mjcf, const std::string& message) {
  std::vector<std::string> candidates;
  for (const char* marker : {"name '", "name = "}) {
    if (std::string name = word_after(message, marker); !name.empty()) candidates.push_back(name);
  }
  for (const char* marker : {"line = ", "line "}) {
    if (std::string n = word_after(message, marker); !n.empty()) candidates.push_back("line " + n);
  }
  for (const std::string& candidate : candidates) {
    for (const auto& [element, key] : mjcf.element_keys) {
      if (element == candidate) return key;
    }
  }
  return kEngineKey;
}

/// MuJoCo's message without its "Error: " prefix and its pointer into the generated document
/// (element, id, line: the key named before the message says where it came from).
std::string readable(std::string message) {
  if (message.rfind("Error: ", 0) == 0) message.erase(0, 7);
  for (const char* tail : {" Object name", " Element name", " Element '"}) {
    const std::size_t at = message.find(tail);
    if (at != std::string::npos) message.erase(at);
  }
  return message;
}

char g_last_warning[512] = "";

}  // namespace

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = [](const char* msg) {
      throw std::runtime_error(std::string("MuJoCo error: ") + msg);
    };
    mju_user_warning = [](const char* msg) {
      std::snprintf(g_last_warning, sizeof g_last_warning, "%s", msg);
    };
  });
}

ModelPtr load(const Mjcf& mjcf) {
  install_handlers();
  constexpr const char* kFile = "juggler.xml";
  // mjVFS holds 2000 file names of 1000 characters: about 2 MB, so on the heap.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  struct VfsCleanup {
    mjVFS* vfs;
    ~VfsCleanup() { mj_deleteVFS(vfs); }
  } cleanup{vfs.get()};
  if (mj_makeEmptyFileVFS(vfs.get(), kFile, static_cast<int>(mjcf.xml.size())) != 0) {
    throw Rejected(kEngineKey, "could not make its in-memory file");
  }
  const int slot = mj_findFileVFS(vfs.get(), kFile);
  std::memcpy(vfs->filedata[slot], mjcf.xml.data(), mjcf.xml.size());
  char error[1024] = "";
  mjModel* m = nullptr;
  try {
    m = mj_loadXML(kFile, vfs.get(), error, sizeof error);
  } catch (const std::exception& e) {
    std::snprintf(error, sizeof error, "%s", e.what());
  }
  if (m == nullptr) {
    const std::string full = one_line(error[0] != '\0' ? error : "mj_loadXML failed");
    throw Rejected(blamed_key(mjcf, full), readable(full));
  }
  return ModelPtr(m);
}

}  // namespace juggler::sim::mujoco
