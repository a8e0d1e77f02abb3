#pragma once
/// \file
/// Torque-controlled arms as orocos-kdl chains: forward kinematics, the Jacobian at any point of
/// any link (for J^T F), and inverse dynamics (recursive Newton-Euler) for the model-error
/// residuals. Two arms: seven joints with the kinematics and link masses of the KUKA LWR4 (DLR
/// LWR-III; the thesis's robot and the default), six with a UR5e-like chain (most arms in use have
/// six). Parameters: docs/simulator.md.
#include "cacc/core/error.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace cacc::sim {

/// The most joints a simulated arm has (the LWR4's). Joint values travel as arrays of this size;
/// a six-joint arm leaves the last entry unused (0).
inline constexpr int dof = 7;
using Joints = std::array<double, dof>;
using Vec3 = std::array<double, 3>;

struct LinkSpec {
  double a, alpha, d; ///< standard DH
  double mass;        ///< kg
};

/// KUKA LWR4: DH lengths 0.3105 / 0.4 / 0.39 / 0.078 m, link masses from published identifications
/// (rounded), and a 0.12 m wiping tool of 0.4 kg on the flange.
inline constexpr std::array<LinkSpec, dof> lwr4_links{{
    {0, std::numbers::pi / 2, 0.3105, 2.7},
    {0, -std::numbers::pi / 2, 0.0, 2.7},
    {0, -std::numbers::pi / 2, 0.4, 2.5},
    {0, std::numbers::pi / 2, 0.0, 2.5},
    {0, std::numbers::pi / 2, 0.39, 1.7},
    {0, -std::numbers::pi / 2, 0.0, 1.6},
    {0, 0, 0.078, 0.3},
}};
/// UR5e-like: Universal Robots' published DH parameters and link masses of the UR5e (d1 0.1625,
/// a2 -0.425, a3 -0.3922, d4 0.1333, d5 0.0997, d6 0.0996 m; 3.761 / 8.058 / 2.846 / 1.37 / 1.3 /
/// 0.365 kg). The seventh entry is unused.
inline constexpr std::array<LinkSpec, dof> ur5e_links{{
    {0, std::numbers::pi / 2, 0.1625, 3.761},
    {-0.425, 0, 0, 8.058},
    {-0.3922, 0, 0, 2.846},
    {0, std::numbers::pi / 2, 0.1333, 1.37},
    {0, -std::numbers::pi / 2, 0.0997, 1.3},
    {0, 0, 0.0996, 0.365},
    {0, 0, 0, 0},
}};
inline constexpr double tool_length = 0.12, tool_mass = 0.4;

/// Which arm: seven joints (LWR4, the default) or six (UR5e-like).
enum class ArmKind : std::uint8_t { seven, six };

/// An arm's chain and the task's poses on it (where the wiper rack, the panel and the place the
/// arm moves on to are, in its joint space: the same task in front of either arm).
struct ArmSpec {
  ArmKind kind;
  int joints;
  const std::array<LinkSpec, dof>* links;
  const char* joint_prefix; ///< the log's joint names: prefix + 1-based joint number
  Joints home, rack, panel, away;
};

inline const ArmSpec& arm_spec(ArmKind k) {
  // The LWR4's poses are those of the simulator since cacc 0.1.0 (a seed's log is unchanged);
  // the UR5e's keep the wrist off its singularity (joint 5 near -pi/2) and the elbow bent.
  static const ArmSpec seven{ArmKind::seven,
                             7,
                             &lwr4_links,
                             "lwr_a",
                             {0.0, 0.35, 0.0, -1.3, 0.0, 1.1, 0.0},
                             {0.6, 0.7, 0.0, -1.2, 0.0, 1.2, 0.3},
                             {-0.25, 0.9, 0.0, -1.0, 0.0, 1.25, 0.0},
                             {0.9, 0.2, 0.3, -1.6, 0.2, 0.9, 0.0}};
  static const ArmSpec six{ArmKind::six,
                           6,
                           &ur5e_links,
                           "ur_j",
                           {0.0, -1.57, 1.57, -1.57, -1.57, 0.0, 0.0},
                           {0.6, -1.3, 1.6, -1.9, -1.57, 0.3, 0.0},
                           {-0.25, -1.0, 1.8, -2.4, -1.57, 0.0, 0.0},
                           {0.9, -1.7, 1.2, -1.1, -1.4, 0.0, 0.0}};
  return k == ArmKind::six ? six : seven;
}

/// "seven" / "lwr4" -> seven, "six" / "ur5e" -> six (cacc-simulate --arm); throws otherwise.
inline ArmKind parse_arm(const std::string& s) {
  if (s == "seven" || s == "lwr4" || s == "7") return ArmKind::seven;
  if (s == "six" || s == "ur5e" || s == "6") return ArmKind::six;
  throw Error("--arm: unknown arm '" + s + "' (seven or lwr4, six or ur5e)");
}

class Arm {
public:
  /// mass_scale scales every link mass (a model that is off by a few per cent).
  explicit Arm(ArmKind kind = ArmKind::seven, double mass_scale = 1.0)
      : spec_(&arm_spec(kind)), n_(spec_->joints) {
    for (int i = 0; i < n_; ++i) {
      const auto& l = (*spec_->links)[std::size_t(i)];
      const KDL::Frame tip = KDL::Frame::DH(l.a, l.alpha, l.d, 0.0);
      // The link's body runs from the previous joint's frame to this one: centre of mass half
      // way, inertia of a 6 cm radius cylinder of that length (and a 10 cm housing at least).
      const KDL::Vector prev = tip.Inverse() * KDL::Vector::Zero();
      const double len = std::max(prev.Norm(), 0.1), m = l.mass * mass_scale, r = 0.06;
      const double across = m * (r * r / 4 + len * len / 12), along = m * r * r / 2;
      chain_.addSegment(KDL::Segment(
          KDL::Joint(KDL::Joint::RotZ), tip,
          KDL::RigidBodyInertia(m, prev * 0.5, KDL::RotationalInertia(across, across, along))));
      link_len_[std::size_t(i)] = prev.Norm();
    }
    chain_.addSegment(KDL::Segment(
        KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(0, 0, tool_length)),
        KDL::RigidBodyInertia(tool_mass * mass_scale, KDL::Vector(0, 0, -tool_length / 2))));
    fk_ = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain_);
    id_ = std::make_unique<KDL::ChainIdSolver_RNE>(chain_, KDL::Vector(0, 0, -9.81));
    for (int i = 0; i <= n_; ++i) {
      KDL::Chain sub;
      for (int k = 0; k <= i && k < int(chain_.getNrOfSegments()); ++k)
        sub.addSegment(chain_.getSegment(unsigned(k)));
      sub_.push_back(sub);
    }
    for (auto& c : sub_) jac_.push_back(std::make_unique<KDL::ChainJntToJacSolver>(c));
  }
  Arm(const Arm&) = delete;
  Arm& operator=(const Arm&) = delete;

  /// The arm's joint count (7 or 6); link joints() is the tool.
  int joints() const noexcept { return n_; }
  const ArmSpec& spec() const noexcept { return *spec_; }

  /// Position of a point `offset` (in link i's DH frame) of link i (0-based; i = joints() is the
  /// tool).
  Vec3 point(const Joints& q, int link, const Vec3& offset = {0, 0, 0}) const {
    KDL::Frame f;
    fk_->JntToCart(to_kdl(q), f, link + 1);
    const KDL::Vector p = f * KDL::Vector(offset[0], offset[1], offset[2]);
    return {p.x(), p.y(), p.z()};
  }
  /// Tool tip position.
  Vec3 tip(const Joints& q) const { return point(q, n_); }

  /// tau = J(point)^T F for a force F (base frame, N) acting at `offset` on link `link`.
  Joints torque_from_force(const Joints& q, int link, const Vec3& offset, const Vec3& force) const {
    const int segs = link + 1;
    KDL::JntArray qk(unsigned(std::min(segs, n_)));
    for (unsigned k = 0; k < qk.rows(); ++k) qk(k) = q[k];
    KDL::Jacobian j(qk.rows());
    jac_[std::size_t(link)]->JntToJac(qk, j);
    // KDL's Jacobian refers to the sub-chain's tip; move the reference to the point of contact.
    KDL::Frame f;
    fk_->JntToCart(to_kdl(q), f, segs);
    const KDL::Vector p = f.M * KDL::Vector(offset[0], offset[1], offset[2]);
    j.changeRefPoint(p);
    Joints tau{};
    for (unsigned k = 0; k < qk.rows(); ++k)
      tau[k] = j(0, k) * force[0] + j(1, k) * force[1] + j(2, k) * force[2];
    return tau;
  }

  /// Inverse dynamics M(q) qdd + C(q, qd) qd + g(q).
  Joints inverse_dynamics(const Joints& q, const Joints& qd, const Joints& qdd) const {
    KDL::JntArray tau{unsigned(n_)};
    KDL::Wrenches none(chain_.getNrOfSegments(), KDL::Wrench::Zero());
    if (id_->CartToJnt(to_kdl(q), to_kdl(qd), to_kdl(qdd), none, tau) < 0)
      throw Error("inverse dynamics failed");
    Joints out{};
    for (int k = 0; k < n_; ++k) out[std::size_t(k)] = tau(unsigned(k));
    return out;
  }

  /// Length of link i's body (distance between its joint frames; 0 for the short housings).
  double link_length(int i) const { return link_len_[std::size_t(i)]; }

private:
  KDL::JntArray to_kdl(const Joints& q) const {
    KDL::JntArray a{unsigned(n_)};
    for (int k = 0; k < n_; ++k) a(unsigned(k)) = q[std::size_t(k)];
    return a;
  }
  const ArmSpec* spec_;
  int n_;
  KDL::Chain chain_;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk_;
  std::unique_ptr<KDL::ChainIdSolver_RNE> id_;
  std::vector<KDL::Chain> sub_;
  std::vector<std::unique_ptr<KDL::ChainJntToJacSolver>> jac_;
  std::array<double, dof> link_len_{};
};

} // namespace cacc::sim
