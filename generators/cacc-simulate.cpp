// cacc-simulate: a realistic torque log of the thesis's wiping task on a simulated LWR4.
//   cacc-simulate --seed S --out LOG.h5 [--duration SECONDS] [--plot LOG.png] [--four-classes]
#include "cacc/io/atomic.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/plot/log.hpp"
#include "cacc/sim/simulator.hpp"

#include "common/flags.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{
      "cacc-simulate: simulate the thesis's task (approach, take the wiper, three wipes, a "
      "collision, react, move away) and write the observer's tau_ext with labels"};
  cacc::sim::SimOptions opt;
  std::string out, plot;
  app.add_option("--seed", opt.seed, "random seed; the same seed gives the same log")
      ->check(cacc::apps::integer_range(0))
      ->required();
  app.add_option("--out", out, "output log (HDF5, docs/log-format.md)")->required();
  app.add_option("--duration", opt.duration_s,
                 "seconds; longer than one task (25-35 s) repeats it with new parameters")
      ->check(cacc::apps::real_range(0, 86400));
  app.add_flag("--four-classes", opt.four_classes,
               "label a collision during a contact 3 (Contact+Collision)");
  app.add_option("--plot", plot, "also draw the log as a PNG (joints over time, labels shaded)");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    // Both outputs are checked before the simulation, and the plot is drawn before the log is
    // written: a bad --plot leaves no log behind.
    cacc::io::check_writable(out);
    if (!plot.empty()) cacc::io::check_writable(plot);
    const auto log = cacc::sim::simulate(opt);
    cacc::io::write_log(out, log);
    std::size_t counts[4] = {};
    for (auto l : log.label) ++counts[l];
    std::cout << "wrote " << out << ": " << log.samples() / 1000.0 << " s, " << log.events.size()
              << " events; samples No Contact " << counts[0] << ", Contact " << counts[1]
              << ", Collision " << counts[2]
              << (opt.four_classes ? ", Contact+Collision " + std::to_string(counts[3]) : "")
              << "\n";
    for (const auto& e : log.events)
      std::cout << "  " << e.start_ms << "-" << e.end_ms << " ms  " << e.description << "  (peak "
                << e.peak_force_n << " N)\n";
    if (!plot.empty()) {
      cacc::image::write_png(plot, cacc::plot::plot_log(log, "cacc-simulate --seed " +
                                                                 std::to_string(opt.seed) +
                                                                 ": tau_ext per joint [Nm]"));
      std::cout << "plot: " << plot << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "cacc-simulate: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
