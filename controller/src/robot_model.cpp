#include "remedi/controller/robot_model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

namespace remedi {
namespace {

// Names of the fixed frames that the controller needs. They are part of the model's
// contract (docs/model-parameters.md), so they are not configurable.
constexpr const char* kFlangeLink = "flange";
constexpr const char* kFtLink = "ft_frame";

// Collects urdfdom's console_bridge messages so that a parse error reaches our exception
// instead of stderr. console_bridge is process-global, hence the mutex.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

// "FILE:LINE" of the first `needle` in the XML text (line 1 when it is not found), and the
// raw value of the attribute `attr` of the first `element` after it ("" when absent).
std::string lineOf(const std::string& xml, const std::string& source, const std::string& needle,
                   std::size_t& at) {
  at = xml.find(needle);
  const std::size_t upto = at == std::string::npos ? 0 : at;
  return source + ":" +
         std::to_string(1 + std::count(xml.begin(), xml.begin() + static_cast<long>(upto), '\n'));
}
std::string rawAttribute(const std::string& xml, std::size_t from, const std::string& element,
                         const std::string& attr) {
  if (from == std::string::npos) return "";
  const std::size_t e = xml.find("<" + element, from);
  if (e == std::string::npos) return "";
  const std::size_t a = xml.find(attr + "=\"", e);
  const std::size_t close = xml.find('>', e);
  if (a == std::string::npos || a > close) return "";
  const std::size_t v = a + attr.size() + 2;
  return xml.substr(v, xml.find('"', v) - v);
}

// Every <inertial> is physical: a finite mass > 0 and a finite, positive definite inertia
// whose principal moments satisfy the triangle inequality. urdfdom reads "abc" as 0 and
// "nan" as NaN without a word; the raw text is quoted back.
void checkInertials(const urdf::ModelInterface& urdf, const std::string& xml,
                    const std::string& source) {
  for (const auto& [name, link] : urdf.links_) {
    if (!link || !link->inertial) continue;
    const urdf::Inertial& in = *link->inertial;
    std::size_t at = 0;
    const std::string loc = lineOf(xml, source, "<link name=\"" + name + "\"", at);
    if (!std::isfinite(in.mass) || !(in.mass > 0.0)) {
      const std::string raw = rawAttribute(xml, at, "mass", "value");
      throw ModelError(loc + ": link '" + name +
                       "' inertial.mass: expected a finite mass > 0 kg, got '" +
                       (raw.empty() ? std::to_string(in.mass) : raw) + "'");
    }
    Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    auto got = [&] {
      std::string s;
      for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
        s += (s.empty() ? "" : " ") + std::string(a) + "=" + rawAttribute(xml, at, "inertia", a);
      }
      return s;
    };
    if (!I.allFinite()) {
      throw ModelError(loc + ": link '" + name +
                       "' inertial.inertia: expected finite numbers, got " + got());
    }
    const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(I);
    const Vector3d m = eig.eigenvalues();  // ascending
    if (!(m[0] > 0.0) || m[2] > m[0] + m[1] * (1.0 + 1e-9)) {
      throw ModelError(loc + ": link '" + name +
                       "' inertial.inertia: expected a positive definite inertia whose principal "
                       "moments satisfy the triangle inequality, got " +
                       got());
    }
  }
}

Isometry3d toIsometry(const urdf::Pose& pose) {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = Vector3d(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond quat(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  X.linear() = quat.normalized().toRotationMatrix();
  return X;
}

BodyInertia inertiaOf(const urdf::Link& link) {
  BodyInertia body;
  if (!link.inertial) return body;
  const urdf::Inertial& in = *link.inertial;
  const Isometry3d X_link_inertial = toIsometry(in.origin);
  Matrix3d I_inertial;
  I_inertial << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  body.mass = in.mass;
  body.com = X_link_inertial.translation();
  const Matrix3d& R = X_link_inertial.linear();
  body.inertia_com = R * I_inertial * R.transpose();
  return body;
}

// Mass of `link` and of every link hanging below it through fixed joints, in link's frame.
BodyInertia fixedSubtreeInertia(const urdf::Link& link) {
  BodyInertia total = inertiaOf(link);
  for (const auto& child : link.child_links) {
    const auto& joint = child->parent_joint;
    if (joint->type != urdf::Joint::FIXED) continue;
    const Isometry3d X_link_child = toIsometry(joint->parent_to_joint_origin_transform);
    total = combine(total, transformed(X_link_child, fixedSubtreeInertia(*child)));
  }
  return total;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ModelError(
        path + ": cannot open URDF file: expected a readable file, got " +
        (std::filesystem::exists(path) ? "a file that cannot be read" : "no such file"));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

BodyInertia combine(const BodyInertia& a, const BodyInertia& b) {
  BodyInertia out;
  out.mass = a.mass + b.mass;
  if (out.mass <= 0.0) return out;
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  // Parallel-axis theorem: I_c = I_com + m (|r|^2 1 - r r^T) with r from c to the com.
  auto shifted = [&](const BodyInertia& body) {
    const Vector3d r = body.com - out.com;
    return Matrix3d(body.inertia_com +
                    body.mass * (r.squaredNorm() * Matrix3d::Identity() - r * r.transpose()));
  };
  out.inertia_com = shifted(a) + shifted(b);
  return out;
}

BodyInertia transformed(const Isometry3d& X_AB, const BodyInertia& in_B) {
  BodyInertia out;
  out.mass = in_B.mass;
  out.com = X_AB * in_B.com;
  out.inertia_com = X_AB.linear() * in_B.inertia_com * X_AB.linear().transpose();
  return out;
}

std::uint64_t RobotModel::nextInstance() {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

RobotModel RobotModel::fromUrdfFile(const std::string& path, const std::string& base_link,
                                    const std::string& tip_link) {
  return fromUrdfString(readFile(path), path, base_link, tip_link);
}

RobotModel RobotModel::fromUrdfString(const std::string& urdf_xml, const std::string& source,
                                      const std::string& base_link, const std::string& tip_link) {
  urdf::ModelInterfaceSharedPtr urdf;
  {
    static std::mutex console_mutex;
    std::lock_guard<std::mutex> lock(console_mutex);
    CapturingHandler handler;
    console_bridge::useOutputHandler(&handler);
    urdf = urdf::parseURDF(urdf_xml);
    console_bridge::restorePreviousOutputHandler();
    if (!urdf) {
      throw ModelError(source + ": malformed URDF: expected a valid <robot> document, got: " +
                       (handler.messages.empty() ? "a parse failure" : handler.messages));
    }
  }

  checkInertials(*urdf, urdf_xml, source);

  auto need_link = [&](const std::string& name) {
    auto link = urdf->getLink(name);
    if (!link) {
      throw ModelError(source + ": link '" + name + "': expected it in the URDF, got no such link");
    }
    return link;
  };
  need_link(base_link);
  auto tip = need_link(tip_link);
  auto flange = need_link(kFlangeLink);
  auto ft = need_link(kFtLink);

  // Walk from the tip up to the base, collecting the joints on the way.
  std::vector<urdf::JointConstSharedPtr> chain;
  for (auto link = tip; link->name != base_link;) {
    auto joint = link->parent_joint;
    if (!joint) {
      throw ModelError(source + ": chain: expected '" + tip_link + "' below '" + base_link +
                       "', got a chain that ends at root '" + link->name + "'");
    }
    chain.push_back(joint);
    link = urdf->getLink(joint->parent_link_name);
  }
  std::reverse(chain.begin(), chain.end());

  RobotModel model;
  Isometry3d X_pending = Isometry3d::Identity();  // fixed joints not yet folded in
  int n = 0;
  std::string link7_name;
  for (const auto& joint : chain) {
    const Isometry3d X = toIsometry(joint->parent_to_joint_origin_transform);
    if (joint->type == urdf::Joint::FIXED) {
      if (n < kNumJoints) X_pending = X_pending * X;
      continue;
    }
    if (joint->type != urdf::Joint::REVOLUTE) {
      throw ModelError(source + ": joint '" + joint->name +
                       "': expected revolute or fixed joints only on the chain, got type " +
                       std::to_string(joint->type));
    }
    if (n == kNumJoints) {
      throw ModelError(source + ": chain: expected 7 revolute joints from '" + base_link +
                       "' to '" + tip_link + "', got more (joint '" + joint->name + "')");
    }
    if (!joint->limits) {
      throw ModelError(source + ": joint '" + joint->name + "': expected a <limit>, got none");
    }
    model.joint_names_[n] = joint->name;
    model.X_parent_joint_[n] = X_pending * X;
    X_pending.setIdentity();
    Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    if (axis.norm() < 1e-12) {
      throw ModelError(source + ": joint '" + joint->name +
                       "': expected a non-zero axis, got 0 0 0");
    }
    model.axis_joint_[n] = axis.normalized();
    const auto& lim = *joint->limits;
    if (!(lim.lower < lim.upper) || !(lim.velocity > 0.0) || !(lim.effort > 0.0)) {
      throw ModelError(source + ": joint '" + joint->name +
                       "': limit: expected lower < upper and velocity, effort > 0, got lower=" +
                       std::to_string(lim.lower) + " upper=" + std::to_string(lim.upper) +
                       " velocity=" + std::to_string(lim.velocity) +
                       " effort=" + std::to_string(lim.effort));
    }
    model.limits_[n] = {lim.lower, lim.upper, lim.velocity, lim.effort};
    model.links_[n] = fixedSubtreeInertia(*urdf->getLink(joint->child_link_name));
    if (n == kNumJoints - 1) link7_name = joint->child_link_name;
    ++n;
  }
  if (n != kNumJoints) {
    throw ModelError(source + ": chain: expected 7 revolute joints from '" + base_link + "' to '" +
                     tip_link + "', got " + std::to_string(n));
  }

  // Fixed frames below link 7: compose the fixed joints from link 7 down to each frame.
  auto pose_in_link7 = [&](const urdf::LinkConstSharedPtr& frame) {
    Isometry3d X = Isometry3d::Identity();
    for (auto link = frame; link->name != link7_name;) {
      auto joint = link->parent_joint;
      if (!joint || joint->type != urdf::Joint::FIXED) {
        throw ModelError(source + ": link '" + frame->name + "': expected it fixed below '" +
                         link7_name + "', got it elsewhere in the tree");
      }
      X = toIsometry(joint->parent_to_joint_origin_transform) * X;
      link = urdf->getLink(joint->parent_link_name);
    }
    return X;
  };
  model.X_L7_flange_ = pose_in_link7(flange);
  model.X_L7_ft_ = pose_in_link7(ft);
  model.X_L7_tip_ = pose_in_link7(tip);
  model.tool_below_ft_ = fixedSubtreeInertia(*ft);
  return model;
}

double RobotModel::totalMass() const {
  double m = 0.0;
  for (const auto& link : links_) m += link.mass;
  return m;
}

int RobotModel::firstJointOutsideLimits(const Vector7d& q) const {
  for (int i = 0; i < kNumJoints; ++i) {
    if (q[i] < limits_[i].lower || q[i] > limits_[i].upper) return i;
  }
  return -1;
}

}  // namespace remedi
