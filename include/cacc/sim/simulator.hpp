#pragma once
/// \file
/// The thesis's task on a simulated LWR4, as a momentum observer would report it
/// (docs/simulator.md): approach a solar panel, take the wiper (a short intended contact), three
/// wipes across the panel (normal force ramped to 10-30 N, Coulomb friction with stick-slip
/// vibration), a collision on a random link while moving on (Hunt-Crossley-like impact of 10-80 ms,
/// 30-250 N), the reaction (stop, or stop and retract), then move away; the calibrated sensing
/// model scales these forces (SensorModel::contact_scale, collision_scale). tau_ext is the true
/// J^T F plus model-error residuals that grow with velocity and acceleration, as the sensing model
/// reports them: calibrated (the default, fitted to the real robot's images: a static offset,
/// an elastic joint, sensor noise through a wide-band observer) or legacy (cacc 0.1.0's: an
/// observer of gain 25-100 1/s, white noise and coarse quantisation after it). Labels, per-joint
/// labels and events come from the simulation.
#include "cacc/core/random.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/sim/arm.hpp"
#include "cacc/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace cacc::sim {

/// A range a log's parameter is drawn from; log-uniform when both ends are positive and
/// `log_scale` (scales), uniform otherwise.
struct Range {
  double lo = 0, hi = 0;
  bool log_scale = true;
  double draw(Rng& r) const noexcept {
    if (log_scale && lo > 0 && hi > 0) return std::exp(r.uniform(std::log(lo), std::log(hi)));
    return r.uniform(lo, hi);
  }
};

/// How the robot senses and reports tau_ext: the part of the simulator fitted to the real
/// robot's statistics (docs/simulator.md gives each value's range and how it was fitted;
/// scripts/fit-simulator.py refits them from a thesis-format dataset). Each log draws its values
/// from the ranges. `calibrated()` is the default; `legacy()` is the sensing model of cacc 0.1.0
/// (white noise after the observer, coarse quantisation), kept so that figures measured with it
/// can be reproduced: with it a seed gives the same log as before.
struct SensorModel {
  bool legacy_model = false;
  Range bias{0.06, 0.53}; ///< static offset per joint, Nm (sensor offset, unmodelled statics)
  Range sensor_noise{3.3e-5, 3e-4};    ///< white torque-sensor noise, Nm, entering the observer
  Range output_noise{1e-4, 9e-4};      ///< white noise on the logged estimate, Nm
  Range gain{500, 980};                ///< observer gain, 1/s (first-order residual dynamics)
  Range output_cutoff_hz{0, 0, false}; ///< first-order filter on the logged estimate; 0: none
  /// The joint's elasticity between link and torque sensor: the sensed torque follows the
  /// applied one through a second-order resonance (0 Hz: rigid), so an impact rings.
  Range joint_resonance_hz{40, 90};
  Range joint_damping{0.1, 0.3, false}; ///< damping ratio of that resonance
  double quantum = 1e-4;                ///< logged resolution, Nm
  double stick_slip = 0.71;             ///< scales the stick-slip modulation of the wiping friction
  double contact_vibration = 0.2;       ///< relative vibration of the wiping normal force
  double friction_smoothing = 0.01;     ///< velocity scale (rad/s) of the Coulomb-error tanh
  double collision_scale = 0.125;       ///< scales every collision's drawn peak force
  double contact_scale = 0.21;          ///< scales every intended contact's drawn peak force
  double impact_chatter = 1;            ///< relative fluctuation of a collision's force (bouncing)
  /// Bandwidth of the chatter and of the wiping vibration: each is a unit-variance first-order
  /// low-passed noise of this cutoff; 0: white (a new draw every sample).
  double chatter_hz = 0, vibration_hz = 0;
  double impact_duration_scale = 1; ///< scales every collision's drawn duration (10-80 ms)
  double impact_exponent = 1.5;     ///< force ~ penetration^this (Hunt-Crossley: 1.5)
  /// Wiping noise at the torque sensor: white, relative to the wipe's torque on each joint,
  /// entering the observer past the joint's elasticity (friction's broadband vibration); 0: none.
  double wipe_noise = 0;

  static SensorModel calibrated() { return {}; }
  static SensorModel legacy() {
    SensorModel m;
    m.legacy_model = true;
    return m;
  }
};

struct SimOptions {
  std::uint64_t seed = 1;
  double duration_s = 0;     ///< 0: one task (25-35 s); longer: tasks repeat with new parameters
  bool four_classes = false; ///< label a collision during a contact 3 (Contact+Collision), not 2
  double rate_hz = 1000;
  ArmKind arm = ArmKind::seven; ///< seven joints (LWR4) or six (UR5e-like)
  SensorModel sensor = SensorModel::calibrated();
  /// A joint feels an event (/joint_label) when the event's peak force, applied where and how it
  /// acts, loads that joint with more than this torque (Nm).
  double feel_nm = 1.0;
};

/// An external force acting over [start, end).
struct ForceEvent {
  enum Kind { grasp, wipe, collision } kind = grasp;
  double start = 0, end = 0;
  // grasp / wipe
  double peak = 0, ramp_in = 0.2, ramp_out = 0.2;
  Vec3 dir{0, 0, 1}; ///< grasp: force direction; wipe: panel normal (force on the tool)
  double mu = 0.3, stick_slip_hz = 15, stick_slip_amp = 0.2;
  // collision
  int link = 0;
  Vec3 offset{0, 0, 0};
  double damping = 0.5;
  std::string description;
};

namespace detail {

inline double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (10 - 15 * x + 6 * x * x);
}
inline Vec3 unit(Vec3 v) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return n > 0 ? Vec3{v[0] / n, v[1] / n, v[2] / n} : Vec3{0, 0, 1};
}
inline Joints around(const Joints& q, Rng& r, double spread) {
  Joints out = q;
  for (auto& v : out) v += r.uniform(-spread, spread);
  return out;
}

/// Hunt-Crossley-like impact: penetration sin(pi t / T), force ~ delta^e (1 + c delta') with
/// e = `exponent` (Hunt-Crossley's 1.5 by default), no pulling at separation; normalised to peak 1.
inline double impact_shape(double t, double T, double damping, double exponent = 1.5) {
  if (t < 0 || t >= T) return 0;
  auto g = [&](double s) {
    const double d = std::sin(std::numbers::pi * s / T), dd = std::cos(std::numbers::pi * s / T);
    return std::max(0.0, std::pow(d, exponent) * (1 + damping * std::numbers::pi * dd));
  };
  double peak = 0;
  for (int k = 1; k < 64; ++k) peak = std::max(peak, g(T * k / 64.0));
  return peak > 0 ? g(t) / peak : 0;
}

/// Filters a unit normal draw into a unit-variance first-order low-passed noise of cutoff `hz`
/// (state in `v`); 0 Hz: the draw itself (white).
inline double coloured(double draw, double& v, double hz, double dt) {
  if (!(hz > 0)) return draw;
  const double rho = std::exp(-2 * std::numbers::pi * hz * dt);
  v = rho * v + std::sqrt(1 - rho * rho) * draw;
  return v;
}

} // namespace detail

/// One task's plan: trajectory and force events, starting at time t0 from home.
struct Task {
  Trajectory traj;
  std::vector<ForceEvent> forces;
};

/// The task on an arm (its poses: arm_spec), from t0. The seven-joint arm's draws are those of
/// the simulator since cacc 0.1.0; the six-joint arm's collision link is one of links 2-6.
inline Task plan_task(Rng& r, double t0, bool four_classes, double impact_duration_scale = 1,
                      const ArmSpec& arm = arm_spec(ArmKind::seven)) {
  Task task;
  auto& tr = task.traj;
  auto& fs = task.forces;
  const Joints& home = arm.home;
  tr.hold(home, t0 + r.uniform(0.5, 1.5));
  // Approach the panel and take the wiper: a short intended contact at the tool.
  const Joints rack = detail::around(arm.rack, r, 0.1);
  tr.move(rack, r.uniform(2.0, 3.5));
  {
    ForceEvent g;
    g.kind = ForceEvent::grasp;
    g.start = tr.end() + 0.1;
    g.end = g.start + r.uniform(0.3, 0.6);
    g.peak = r.uniform(5, 10);
    g.ramp_in = g.ramp_out = 0.08;
    g.dir = detail::unit({r.normal(), r.normal(), r.normal()});
    g.description = "take the wiper";
    fs.push_back(g);
    tr.hold(rack, g.end - tr.end() + 0.2);
  }
  // Three wipes across the panel.
  const Joints panel_a = detail::around(arm.panel, r, 0.06);
  Joints panel_b = panel_a;
  panel_b[0] += r.uniform(0.35, 0.5);
  panel_b[3] += r.uniform(-0.1, 0.1);
  tr.move(panel_a, r.uniform(1.5, 2.5));
  const Vec3 normal = detail::unit({r.uniform(-0.3, 0.3), r.uniform(-0.3, 0.3), 1.0});
  const int abrupt = r.chance(0.35) ? r.integer(0, 2) : -1; // a hard case: a strong abrupt contact
  const bool collide_in_contact = r.chance(0.25);           // a hard case: collision mid-wipe
  double wipe_collision_time = -1;
  for (int w = 0; w < 3; ++w) {
    ForceEvent e;
    e.kind = ForceEvent::wipe;
    e.ramp_in = w == abrupt ? r.uniform(0.02, 0.04) : r.uniform(0.15, 0.35);
    e.ramp_out = r.uniform(0.1, 0.25);
    e.peak = w == abrupt ? r.uniform(25, 30) : r.uniform(10, 30);
    e.dir = normal;
    e.mu = r.uniform(0.2, 0.5);
    e.stick_slip_hz = r.uniform(8, 35);
    e.stick_slip_amp = r.uniform(0.1, 0.4);
    const double slide = r.uniform(1.5, 2.5);
    e.start = tr.end();
    tr.hold(w % 2 ? panel_b : panel_a, e.ramp_in);
    tr.move(w % 2 ? panel_a : panel_b, slide);
    tr.hold(w % 2 ? panel_a : panel_b, e.ramp_out);
    e.end = tr.end();
    e.description = w == abrupt ? "wipe (strong abrupt contact)" : "wipe";
    if (w == 1 && collide_in_contact)
      wipe_collision_time = e.start + e.ramp_in + slide * r.uniform(0.3, 0.7);
    fs.push_back(e);
    tr.move(detail::around(w % 2 ? panel_a : panel_b, r, 0.02), r.uniform(0.4, 0.8)); // lift
  }
  tr.hold(tr.last(), r.uniform(0.5, 1.5));
  // Move on; a collision on a random link (or mid-wipe, above); the reaction; move away.
  const Joints away = detail::around(arm.away, r, 0.15);
  const double transfer_start = tr.end();
  const double transfer = r.uniform(2.0, 3.5);
  tr.move(away, transfer);
  ForceEvent c;
  c.kind = ForceEvent::collision;
  const bool soft = r.chance(0.3);
  const double T = (soft ? r.uniform(0.06, 0.08) : r.uniform(0.01, 0.06)) * impact_duration_scale;
  c.peak = soft ? r.uniform(30, 60) : r.uniform(40, 250);
  c.damping = r.uniform(0.2, 1.0);
  c.link = r.integer(1, arm.joints - 1); // links 2-7 (0-based 1..6): the base hardly moves
  c.start = wipe_collision_time > 0 ? wipe_collision_time
                                    : transfer_start + transfer * r.uniform(0.25, 0.7);
  c.end = c.start + T;
  c.dir = detail::unit({r.normal(), r.normal(), r.normal()});
  c.offset = {r.uniform(-0.05, 0.05), r.uniform(-0.05, 0.05), r.uniform(-0.05, 0.05)};
  c.description = std::string("collision on link ") + std::to_string(c.link + 1) +
                  (soft ? " (soft, slow)" : "") + (wipe_collision_time > 0 ? " during a wipe" : "");
  (void)four_classes;
  fs.push_back(c);
  // Reaction: the controller detects it 5-25 ms after the impact ends, then stops (and retracts).
  const double react = c.end + r.uniform(0.005, 0.025);
  tr.brake_at(react, r.uniform(0.05, 0.15), r.uniform(0.8, 1.8));
  if (r.chance(0.5))
    tr.move(tr.at(std::max(react - 0.4, transfer_start)).q, r.uniform(0.3, 0.6)); // retract
  tr.hold(tr.last(), r.uniform(0.3, 0.8));
  tr.move(home, r.uniform(2.0, 3.5));
  return task;
}

/// Errors of the observer's dynamic model, fixed per log: what it reports with no contact at all.
struct ModelError {
  Joints inertia{}, gravity{}, viscous{}, coulomb{}, drift_amp{}, drift_hz{};
  double gain = 50, noise = 0.02, quantum = 0.01;

  static ModelError sample(Rng& r) {
    ModelError m;
    for (int k = 0; k < dof; ++k) {
      const std::size_t j = std::size_t(k);
      m.inertia[j] = r.sign() * r.uniform(0.02, 0.08);
      m.gravity[j] = r.sign() * r.uniform(0.005, 0.02);
      m.viscous[j] = r.sign() * r.uniform(0.1, 0.5);
      m.coulomb[j] = r.sign() * r.uniform(0.05, 0.3);
      m.drift_amp[j] = r.uniform(0.02, 0.1);
      m.drift_hz[j] = r.uniform(0.02, 0.1);
    }
    m.gain = r.uniform(25, 100);
    m.noise = r.uniform(0.01, 0.04);
    m.quantum = r.uniform(0.005, 0.02);
    return m;
  }
};

/// The sensing chain's values for one log, drawn from a SensorModel (from their own random
/// stream, so that the task and the model error are those of the legacy simulator's seed).
struct Sensing {
  Joints bias{}, sensor_noise{}, output_noise{};
  double gain = 50, output_alpha = 1; ///< output filter: y += alpha (x - y); 1: none
  double omega = 0, zeta = 0.2;       ///< joint resonance, rad/s (0: rigid) and damping ratio

  static Sensing sample(const SensorModel& m, std::uint64_t seed, double dt) {
    Rng r(seed ^ 0x5e45e45e45e45e45ULL);
    Sensing s;
    for (std::size_t j = 0; j < std::size_t(dof); ++j) {
      s.bias[j] = r.sign() * m.bias.draw(r);
      s.sensor_noise[j] = m.sensor_noise.draw(r);
      s.output_noise[j] = m.output_noise.draw(r);
    }
    s.gain = m.gain.draw(r);
    const double fc = m.output_cutoff_hz.draw(r);
    if (fc > 0) s.output_alpha = 1 - std::exp(-2 * std::numbers::pi * fc * dt);
    s.omega = 2 * std::numbers::pi * m.joint_resonance_hz.draw(r);
    s.zeta = m.joint_damping.draw(r);
    return s;
  }
};

/// The simulator's own step: 1 ms. Its observer and sensing chain are stable at it (stepped at
/// 10 ms, the observer's explicit update overshot: seed 3, 60 s at 100 Hz gave 55 606 non-finite
/// torques and finite ones up to 1.7e304); a log at a lower rate samples every k-th step, as a
/// controller that logs at 100 Hz reads its 1 kHz observer.
inline constexpr double step_hz = 1000;

namespace detail {
inline io::TorqueLog simulate_at_step(const SimOptions& opt);
}

/// A simulated log at opt.rate_hz (a rate that divides 1 kHz: 1000, 500, ..., 100, ...), simulated
/// at step_hz and sampled at the log's rate; throws if a value is not finite (a simulator that
/// went unstable is a bug, never a log).
inline io::TorqueLog simulate(const SimOptions& opt) {
  const double k = step_hz / opt.rate_hz;
  if (!(opt.rate_hz > 0) || opt.rate_hz > step_hz || std::abs(k - std::round(k)) > 1e-9)
    throw Error("the simulator logs at a rate that divides " + std::to_string(int(step_hz)) +
                " Hz, not " + std::to_string(opt.rate_hz));
  SimOptions at = opt;
  at.rate_hz = step_hz;
  io::TorqueLog full = detail::simulate_at_step(at);
  const auto check = [](const std::vector<double>& v, const char* what) {
    for (double x : v)
      if (!std::isfinite(x))
        throw Error(std::string("the simulator went unstable: a non-finite ") + what);
  };
  check(full.tau, "torque"), check(full.q, "joint position"), check(full.qd, "joint velocity");
  const auto every = std::size_t(std::llround(k));
  if (every == 1) return full;
  io::TorqueLog log = full;
  log.sample_rate_hz = opt.rate_hz;
  const std::size_t J = full.joints(), n = full.samples() / every;
  log.time_ms.resize(n), log.label.resize(n);
  log.tau.resize(n * J), log.q.resize(n * J), log.qd.resize(n * J), log.joint_label.resize(n * J);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t src = i * every;
    log.time_ms[i] = full.time_ms[src], log.label[i] = full.label[src];
    for (std::size_t j = 0; j < J; ++j) {
      log.tau[i * J + j] = full.tau[src * J + j], log.q[i * J + j] = full.q[src * J + j];
      log.qd[i * J + j] = full.qd[src * J + j];
      log.joint_label[i * J + j] = full.joint_label[src * J + j];
    }
  }
  return log;
}

inline io::TorqueLog detail::simulate_at_step(const SimOptions& opt) {
  Rng r(opt.seed);
  const Arm arm(opt.arm);
  const int J = arm.joints(); // the tool is link J
  const ModelError err = ModelError::sample(r);
  const SensorModel& sm = opt.sensor;
  const bool legacy = sm.legacy_model;
  const double dt = 1.0 / opt.rate_hz;
  const Sensing sens = Sensing::sample(sm, opt.seed, dt);
  Rng noise_rng(opt.seed ^ 0x0b5e47e40b5e47e4ULL); // the sensing chain's noise

  std::vector<Task> tasks;
  double t_end = 0;
  do {
    Task task =
        plan_task(r, t_end, opt.four_classes, legacy ? 1 : sm.impact_duration_scale, arm.spec());
    const double target = t_end + r.uniform(25, 35);
    if (task.traj.end() < target) task.traj.hold(task.traj.last(), target - task.traj.end());
    t_end = task.traj.end();
    if (!legacy)
      for (auto& f : task.forces)
        f.peak *= f.kind == ForceEvent::collision ? sm.collision_scale : sm.contact_scale;
    tasks.push_back(std::move(task));
  } while (t_end < opt.duration_s);

  io::TorqueLog log;
  log.sample_rate_hz = opt.rate_hz;
  for (int k = 0; k < J; ++k) {
    log.joint_ids.push_back(k + 1);
    log.joint_names.push_back(arm.spec().joint_prefix + std::to_string(k + 1));
  }
  const std::size_t n = std::size_t(t_end * opt.rate_hz);
  log.tau.resize(n * J);
  log.q.resize(n * J);
  log.qd.resize(n * J);
  log.time_ms.resize(n);
  log.label.assign(n, 0);

  // Which joints feel each event: its peak force at the pose where it starts (a contact: where it
  // is halfway), through the Jacobian transpose.
  std::vector<std::vector<Joints>> feels(tasks.size());
  for (std::size_t ti = 0; ti < tasks.size(); ++ti)
    for (const auto& f : tasks[ti].forces) {
      const bool coll = f.kind == ForceEvent::collision;
      const State at = tasks[ti].traj.at(coll ? f.start : 0.5 * (f.start + f.end));
      const Vec3 F{f.peak * f.dir[0], f.peak * f.dir[1], f.peak * f.dir[2]};
      const Joints tau = coll ? arm.torque_from_force(at.q, f.link, f.offset, F)
                              : arm.torque_from_force(at.q, J, {0, 0, 0}, F);
      Joints m{};
      for (std::size_t j = 0; j < std::size_t(J); ++j) m[j] = std::abs(tau[j]) > opt.feel_nm;
      feels[ti].push_back(m);
    }
  log.joint_label.assign(n * J, 0);

  Joints residual{};                 // the observer's state
  Joints logged{};                   // the output filter's state
  Joints strain{}, strain_rate{};    // the joint resonance's state
  double chatter = 0, vibration = 0; // the coloured fluctuations' states
  for (std::size_t j = 0; j < std::size_t(J); ++j)
    residual[j] = logged[j] = legacy ? 0 : sens.bias[j];
  std::size_t task_index = 0;
  Vec3 last_tip = arm.tip(tasks[0].traj.at(0).q);
  std::vector<double> peak_seen;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) * dt;
    while (task_index + 1 < tasks.size() && t >= tasks[task_index].traj.end()) ++task_index;
    const Task& task = tasks[task_index];
    const State s = task.traj.at(t);
    const Vec3 tip = arm.tip(s.q);
    const Vec3 v{(tip[0] - last_tip[0]) / dt, (tip[1] - last_tip[1]) / dt,
                 (tip[2] - last_tip[2]) / dt};
    last_tip = tip;

    Joints ext{};
    bool contact = false, collision = false;
    Joints felt_contact{}, felt_collision{}; // > 0 where a joint feels an acting event
    Joints wipe_tau{};                       // the wipes' torque on each joint
    auto add = [&](const Joints& tau) {
      for (int k = 0; k < J; ++k) ext[std::size_t(k)] += tau[std::size_t(k)];
    };
    for (std::size_t fi = 0; fi < task.forces.size(); ++fi) {
      const auto& f = task.forces[fi];
      if (t < f.start || t >= f.end) continue;
      const Joints& feel = feels[task_index][fi];
      if (f.kind == ForceEvent::collision) {
        for (std::size_t j = 0; j < std::size_t(J); ++j) felt_collision[j] += feel[j];
        double mag = f.peak * detail::impact_shape(t - f.start, f.end - f.start, f.damping,
                                                   legacy ? 1.5 : sm.impact_exponent);
        if (!legacy && sm.impact_chatter > 0)
          mag = std::max(
              0.0, mag * (1 + sm.impact_chatter * detail::coloured(noise_rng.normal(), chatter,
                                                                   sm.chatter_hz, dt)));
        add(arm.torque_from_force(s.q, f.link, f.offset,
                                  {mag * f.dir[0], mag * f.dir[1], mag * f.dir[2]}));
        collision = true;
        continue;
      }
      const double ramp = std::min(detail::smoothstep((t - f.start) / f.ramp_in),
                                   detail::smoothstep((f.end - t) / f.ramp_out));
      double fn = f.peak * ramp;
      if (f.kind == ForceEvent::grasp) {
        add(arm.torque_from_force(s.q, J, {0, 0, 0},
                                  {fn * f.dir[0], fn * f.dir[1], fn * f.dir[2]}));
      } else {
        // Normal force with a little vibration, Coulomb friction against the sliding direction,
        // modulated by stick-slip (a sawtooth at the slip frequency).
        const double draw = r.normal();
        fn *= 1.0 + (legacy ? 0.03 * draw
                            : sm.contact_vibration *
                                  detail::coloured(draw, vibration, sm.vibration_hz, dt));
        const double dotn = v[0] * f.dir[0] + v[1] * f.dir[1] + v[2] * f.dir[2];
        Vec3 vt{v[0] - dotn * f.dir[0], v[1] - dotn * f.dir[1], v[2] - dotn * f.dir[2]};
        const double speed = std::sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
        const double phase = std::fmod(t * f.stick_slip_hz, 1.0);
        const double amp = legacy ? f.stick_slip_amp : f.stick_slip_amp * sm.stick_slip;
        const double mu = f.mu * (1.0 + amp * (2 * phase - 1)) * std::min(speed / 0.005, 1.0);
        Vec3 force{fn * f.dir[0], fn * f.dir[1], fn * f.dir[2]};
        if (speed > 1e-6)
          for (int a = 0; a < 3; ++a) force[std::size_t(a)] -= mu * fn * vt[std::size_t(a)] / speed;
        const Joints tw = arm.torque_from_force(s.q, J, {0, 0, 0}, force);
        add(tw);
        for (std::size_t j = 0; j < std::size_t(J); ++j) wipe_tau[j] += tw[j];
      }
      contact = contact || fn > 0.5;
      if (fn > 0.5)
        for (std::size_t j = 0; j < std::size_t(J); ++j) felt_contact[j] += feel[j];
    }

    // The observer's input: the true external torque plus what its model gets wrong.
    const Joints full = arm.inverse_dynamics(s.q, s.qd, s.qdd);
    const Joints grav = arm.inverse_dynamics(s.q, {}, {});
    for (int k = 0; k < J; ++k) {
      const std::size_t j = std::size_t(k);
      const double smooth = legacy ? 0.01 : sm.friction_smoothing;
      const double model =
          err.inertia[j] * (full[j] - grav[j]) + err.gravity[j] * grav[j] +
          err.viscous[j] * s.qd[j] + err.coulomb[j] * std::tanh(s.qd[j] / smooth) +
          err.drift_amp[j] * std::sin(2 * std::numbers::pi * err.drift_hz[j] * t + k);
      if (legacy) {
        residual[j] += err.gain * dt * (ext[j] + model - residual[j]);
        const double measured = residual[j] + err.noise * r.normal();
        log.tau[i * J + j] = std::round(measured / err.quantum) * err.quantum;
      } else {
        // Sensor noise enters the observer with the torques; the estimate may be filtered once
        // more before it is logged, with a little noise of its own, at the logged resolution.
        double applied = ext[j] + model;
        if (sens.omega > 0) {
          // y'' = w^2 (u - y) - 2 zeta w y', semi-implicit Euler in 4 sub-steps (w dt / 4 < 0.2)
          const double h = dt / 4, w = sens.omega;
          if (i == 0) strain[j] = applied;
          for (int sub = 0; sub < 4; ++sub) {
            strain_rate[j] +=
                h * (w * w * (applied - strain[j]) - 2 * sens.zeta * w * strain_rate[j]);
            strain[j] += h * strain_rate[j];
          }
          applied = strain[j];
        }
        double input = applied + sens.bias[j] + sens.sensor_noise[j] * noise_rng.normal();
        if (sm.wipe_noise > 0 && wipe_tau[j] != 0)
          input += sm.wipe_noise * std::abs(wipe_tau[j]) * noise_rng.normal();
        residual[j] += sens.gain * dt * (input - residual[j]);
        logged[j] += sens.output_alpha * (residual[j] - logged[j]);
        const double measured = logged[j] + sens.output_noise[j] * noise_rng.normal();
        log.tau[i * J + j] =
            sm.quantum > 0 ? std::round(measured / sm.quantum) * sm.quantum : measured;
      }
      log.q[i * J + j] = s.q[j], log.qd[i * J + j] = s.qd[j];
    }
    log.time_ms[i] = std::int64_t(std::llround(t * 1000)); // t = i dt
    log.label[i] = collision ? (contact && opt.four_classes ? 3 : 2) : contact ? 1 : 0;
    for (std::size_t j = 0; j < std::size_t(J); ++j) {
      const bool cj = felt_contact[j] > 0, kj = felt_collision[j] > 0;
      log.joint_label[i * J + j] = std::uint8_t(kj ? (cj && opt.four_classes ? 3 : 2) : cj ? 1 : 0);
    }
  }

  for (const auto& task : tasks)
    for (const auto& f : task.forces) {
      io::LogEvent e;
      e.start_ms = std::int64_t(std::llround(f.start * 1000));
      e.end_ms = std::int64_t(std::llround(f.end * 1000));
      e.cls = f.kind == ForceEvent::collision ? 2 : 1;
      e.link = f.kind == ForceEvent::collision ? f.link : J;
      e.peak_force_n = f.peak;
      e.description = f.description;
      log.events.push_back(e);
    }
  return log;
}

} // namespace cacc::sim
