// cacc-simulate: a realistic torque log of the thesis's wiping task on a simulated LWR4 (seven
// joints) or a UR5e-like arm (six).
//   cacc-simulate --seed S --out LOG.h5 [--duration SECONDS] [--plot LOG.png] [--four-classes]
//                 [--sensor calibrated|legacy] [--sensor-params P.json] [--feel-nm NM]
//                 [--rate-hz HZ] [--arm seven|six]
#include "cacc/data/windows.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/plot/log.hpp"
#include "cacc/sim/simulator.hpp"

#include "cacc/cli/flags.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <nlohmann/json.hpp>

#include <fstream>

#include <iostream>

namespace {

/// Overrides a sensor model's fields from a JSON object (scripts/fit-simulator.py writes one):
/// ranges as [lo, hi], scalars as numbers; an unknown key or a bad value is refused.
void read_sensor_params(const std::string& path, cacc::sim::SensorModel& m) {
  std::ifstream in(path);
  if (!in) throw cacc::Error(path + ": cannot read the sensor parameters");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    throw cacc::Error(path + ": not valid JSON");
  }
  if (!j.is_object()) throw cacc::Error(path + ": expected a JSON object of sensor parameters");
  auto range = [&](const char* key, cacc::sim::Range& r) {
    const auto& v = j.at(key);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
        !(v[0].get<double>() >= 0) || !(v[1].get<double>() >= v[0].get<double>()) ||
        !std::isfinite(v[1].get<double>()))
      throw cacc::Error(path + ": " + key + " must be [lo, hi] with 0 <= lo <= hi");
    r.lo = v[0].get<double>(), r.hi = v[1].get<double>();
  };
  auto scalar = [&](const char* key, double& x) {
    const auto& v = j.at(key);
    if (!v.is_number() || !(v.get<double>() >= 0) || !std::isfinite(v.get<double>()))
      throw cacc::Error(path + ": " + key + " must be a number >= 0");
    x = v.get<double>();
  };
  for (const auto& [key, value] : j.items()) {
    (void)value;
    if (key == "bias")
      range("bias", m.bias);
    else if (key == "sensor_noise")
      range("sensor_noise", m.sensor_noise);
    else if (key == "output_noise")
      range("output_noise", m.output_noise);
    else if (key == "gain")
      range("gain", m.gain);
    else if (key == "output_cutoff_hz")
      range("output_cutoff_hz", m.output_cutoff_hz);
    else if (key == "joint_resonance_hz")
      range("joint_resonance_hz", m.joint_resonance_hz);
    else if (key == "joint_damping")
      range("joint_damping", m.joint_damping);
    else if (key == "quantum")
      scalar("quantum", m.quantum);
    else if (key == "stick_slip")
      scalar("stick_slip", m.stick_slip);
    else if (key == "contact_vibration")
      scalar("contact_vibration", m.contact_vibration);
    else if (key == "collision_scale")
      scalar("collision_scale", m.collision_scale);
    else if (key == "contact_scale")
      scalar("contact_scale", m.contact_scale);
    else if (key == "impact_chatter")
      scalar("impact_chatter", m.impact_chatter);
    else if (key == "chatter_hz")
      scalar("chatter_hz", m.chatter_hz);
    else if (key == "vibration_hz")
      scalar("vibration_hz", m.vibration_hz);
    else if (key == "impact_duration_scale")
      scalar("impact_duration_scale", m.impact_duration_scale);
    else if (key == "impact_exponent")
      scalar("impact_exponent", m.impact_exponent);
    else if (key == "wipe_noise")
      scalar("wipe_noise", m.wipe_noise);
    else if (key == "friction_smoothing")
      scalar("friction_smoothing", m.friction_smoothing);
    else if (key.starts_with("_"))
      continue; // comments
    else
      throw cacc::Error(path + ": unknown sensor parameter '" + key + "'");
  }
  if (m.gain.lo <= 0) throw cacc::Error(path + ": gain must be positive");
  if (m.impact_duration_scale <= 0)
    throw cacc::Error(path + ": impact_duration_scale must be positive");
  if (m.impact_exponent <= 0) throw cacc::Error(path + ": impact_exponent must be positive");
  if (m.friction_smoothing <= 0) throw cacc::Error(path + ": friction_smoothing must be positive");
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "cacc-simulate: simulate the thesis's task (approach, take the wiper, three wipes, a "
      "collision, react, move away) and write the observer's tau_ext with labels"};
  cacc::sim::SimOptions opt;
  std::string out, plot;
  app.add_option("--seed", opt.seed, "random seed; the same seed gives the same log")
      ->check(cacc::cli::integer_range(0))
      ->required();
  app.add_option("--out", out, "output log (HDF5, docs/log-format.md)")->required();
  app.add_option("--duration", opt.duration_s,
                 "seconds; longer than one task (25-35 s) repeats it with new parameters")
      ->check(cacc::cli::real_range(0, 86400));
  app.add_option("--rate-hz", opt.rate_hz,
                 "sample rate: 1000, or a rate cacc cuts windows at (a whole number of ms a "
                 "sample that divides 100 ms: 500, 250, 200, 100 Hz, ...)")
      ->check(cacc::cli::real_range(10, 1000))
      ->capture_default_str();
  std::string arm = "seven";
  app.add_option("--arm", arm,
                 "the arm: seven (a KUKA LWR4, the thesis's robot) or six (a UR5e-like chain); "
                 "lwr4 and ur5e are accepted too")
      ->check(CLI::IsMember({"seven", "six", "lwr4", "ur5e"}))
      ->capture_default_str();
  app.add_flag("--four-classes", opt.four_classes,
               "label a collision during a contact 3 (Contact+Collision)");
  app.add_option("--feel-nm", opt.feel_nm,
                 "a joint feels an event (/joint_label) when its peak force loads the joint "
                 "with more than this torque, Nm")
      ->check(cacc::cli::non_negative_real())
      ->capture_default_str();
  std::string sensor = "calibrated", sensor_params;
  app.add_option("--sensor", sensor,
                 "sensing model: calibrated (fitted to the real robot, docs/simulator.md) or "
                 "legacy (cacc 0.1.0's: white noise after the observer)")
      ->check(CLI::IsMember({"calibrated", "legacy"}))
      ->capture_default_str();
  app.add_option("--sensor-params", sensor_params,
                 "JSON file overriding the calibrated sensing model's parameters "
                 "(scripts/fit-simulator.py writes one)")
      ->check(CLI::ExistingFile);
  app.add_option("--plot", plot, "also draw the log as a PNG (joints over time, labels shaded)");
  app.footer("Example:\n  cacc-simulate --seed 3 --duration 300 --out sim3.h5 --plot sim3.png");
  cacc::cli::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    // Both outputs are checked before the simulation; both are written or neither.
    if (sensor == "legacy") {
      if (!sensor_params.empty())
        throw cacc::Error("--sensor-params overrides the calibrated model, not --sensor legacy");
      opt.sensor = cacc::sim::SensorModel::legacy();
    }
    if (!sensor_params.empty()) read_sensor_params(sensor_params, opt.sensor);
    opt.arm = cacc::sim::parse_arm(arm);
    if (cacc::data::window_period_ms(opt.rate_hz) == 0)
      throw cacc::Error("--rate-hz " + cacc::data::number_str(opt.rate_hz) +
                        ": not a whole number of milliseconds a sample that divides 100 ms");
    cacc::io::check_writable(out);
    if (!plot.empty()) cacc::io::check_writable(plot);
    const auto log = cacc::sim::simulate(opt);
    const cv::Mat picture =
        plot.empty()
            ? cv::Mat()
            : cacc::plot::plot_log(log, "cacc-simulate --seed " + std::to_string(opt.seed) +
                                            ": tau_ext per joint [Nm]");
    // The plot first: when it cannot be written, nothing has changed (a log already at --out
    // stays as it was); when the log then cannot be written, the plot goes too.
    if (!plot.empty()) cacc::image::write_png(plot, picture);
    try {
      cacc::io::write_log(out, log);
    } catch (...) {
      std::error_code ec;
      if (!plot.empty()) std::filesystem::remove(plot, ec);
      throw;
    }
    std::size_t counts[4] = {};
    for (auto l : log.label) ++counts[l];
    std::cout << "wrote " << out << ": " << double(log.samples()) / opt.rate_hz << " s, "
              << log.events.size() << " events; samples No Contact " << counts[0] << ", Contact "
              << counts[1] << ", Collision " << counts[2]
              << (opt.four_classes ? ", Contact+Collision " + std::to_string(counts[3]) : "")
              << "\n";
    for (const auto& e : log.events)
      std::cout << "  " << e.start_ms << "-" << e.end_ms << " ms  " << e.description << "  (peak "
                << e.peak_force_n << " N)\n";
    if (!plot.empty()) std::cout << "plot: " << plot << "\n";
  } catch (const std::exception& e) {
    std::cerr << "cacc-simulate: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
