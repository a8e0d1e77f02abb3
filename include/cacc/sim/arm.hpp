#pragma once
/// \file
/// A 7-DoF torque-controlled arm with the kinematics and link masses of the KUKA LWR4 (DLR
/// LWR-III), built as an orocos-kdl chain: forward kinematics, the Jacobian at any point of any
/// link (for J^T F), and inverse dynamics (recursive Newton-Euler) for the model-error residuals.
/// Parameters: docs/simulator.md.
#include "cacc/core/error.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <array>
#include <memory>
#include <numbers>
#include <vector>

namespace cacc::sim {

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
inline constexpr double tool_length = 0.12, tool_mass = 0.4;

class Arm {
public:
  /// mass_scale scales every link mass (a model that is off by a few per cent).
  explicit Arm(double mass_scale = 1.0) {
    for (int i = 0; i < dof; ++i) {
      const auto& l = lwr4_links[std::size_t(i)];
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
    for (int i = 0; i <= dof; ++i) {
      KDL::Chain sub;
      for (int k = 0; k <= i && k < int(chain_.getNrOfSegments()); ++k)
        sub.addSegment(chain_.getSegment(unsigned(k)));
      sub_.push_back(sub);
    }
    for (auto& c : sub_) jac_.push_back(std::make_unique<KDL::ChainJntToJacSolver>(c));
  }
  Arm(const Arm&) = delete;
  Arm& operator=(const Arm&) = delete;

  /// Position of a point `offset` (in link i's DH frame) of link i (0-based; i = dof is the tool).
  Vec3 point(const Joints& q, int link, const Vec3& offset = {0, 0, 0}) const {
    KDL::Frame f;
    fk_->JntToCart(to_kdl(q), f, link + 1);
    const KDL::Vector p = f * KDL::Vector(offset[0], offset[1], offset[2]);
    return {p.x(), p.y(), p.z()};
  }
  /// Tool tip position.
  Vec3 tip(const Joints& q) const { return point(q, dof); }

  /// tau = J(point)^T F for a force F (base frame, N) acting at `offset` on link `link`.
  Joints torque_from_force(const Joints& q, int link, const Vec3& offset, const Vec3& force) const {
    const int segs = link + 1;
    KDL::JntArray qk(unsigned(std::min(segs, dof)));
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
    KDL::JntArray tau(dof);
    KDL::Wrenches none(chain_.getNrOfSegments(), KDL::Wrench::Zero());
    if (id_->CartToJnt(to_kdl(q), to_kdl(qd), to_kdl(qdd), none, tau) < 0)
      throw Error("inverse dynamics failed");
    Joints out{};
    for (int k = 0; k < dof; ++k) out[std::size_t(k)] = tau(unsigned(k));
    return out;
  }

  /// Length of link i's body (distance between its joint frames; 0 for the short housings).
  double link_length(int i) const { return link_len_[std::size_t(i)]; }

private:
  static KDL::JntArray to_kdl(const Joints& q) {
    KDL::JntArray a(dof);
    for (int k = 0; k < dof; ++k) a(unsigned(k)) = q[std::size_t(k)];
    return a;
  }
  KDL::Chain chain_;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk_;
  std::unique_ptr<KDL::ChainIdSolver_RNE> id_;
  std::vector<KDL::Chain> sub_;
  std::vector<std::unique_ptr<KDL::ChainJntToJacSolver>> jac_;
  std::array<double, dof> link_len_{};
};

} // namespace cacc::sim
