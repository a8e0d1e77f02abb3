// cacc-mine: a trained model's hard examples on labelled logs it trained on (docs/realtime.md,
// "Hard-example mining"): each log runs through the real-time loop cacc-replay runs, and every
// window the loop calls Collision with at least --false-alarm-probability where no collision is
// labelled within --margin-ms, and every window labelled Collision whose Collision probability
// stays below --missed-probability, is listed. `cacc-dataset --hard-examples` adds the list's
// windows to a training set again, `cacc-train --init` fine-tunes the model on it.
//   cacc-mine --model M.h5 --logs train-*.h5 --out hard.csv [--false-alarm-probability 0.9]
//             [--missed-probability 0.5] [--margin-ms 200]
#include "cacc/data/hard_examples.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/registry/loops.hpp"
#include "common/flags.hpp"
#include "common/log_options.hpp"
#include "common/loop_messages.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <vector>

using namespace cacc;

int main(int argc, char** argv) {
  CLI::App app{"cacc-mine: list a model's false Collision alarms and missed collisions on "
               "labelled logs (the windows to train it on again: cacc-dataset --hard-examples)"};
  std::string model, out;
  std::vector<std::string> logs;
  data::MiningRules rules;
  apps::LogFlags log_flags;
  app.add_option("--model", model, "model file (HDF5)")->required();
  app.add_option("--logs,--log", logs, "labelled logs the model trained on")->required();
  app.add_option("--out", out, "the list of hard windows (';'-separated text)")->required();
  app.add_option("--false-alarm-probability", rules.false_alarm_probability,
                 "a false alarm's Collision probability, at least")
      ->check(apps::real_range(0, 1))
      ->capture_default_str();
  app.add_option("--missed-probability", rules.missed_probability,
                 "a missed collision's Collision probability, below")
      ->check(apps::real_range(0, 1))
      ->capture_default_str();
  app.add_option("--margin-ms", rules.margin_ms,
                 "no collision labelled this close to a false alarm's decision point")
      ->check(apps::integer_range(0, 100000000))
      ->capture_default_str();
  log_flags.add(app);
  app.footer("Example:\n  cacc-mine --model M.h5 --logs train-1.h5 train-2.h5 --out hard.csv\n"
             "  cacc-dataset --logs train-*.h5 --hard-examples hard.csv ... --out ds.h5\n"
             "  cacc-train --dataset ds.h5 --init M.h5 --epochs 3 --learning-rate 3e-4 ...");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    data::check_mining_rules(rules);
    io::check_writable(out);
    io::check_not_input(out, "--out", logs);
    const registry::ModelLoop loop = registry::loop_for(model);
    rt::StreamConfig cfg = loop.config();
    cfg.collision_probability = 0; // plain argmax: the rules read the probabilities
    const bool whole_arm = loop.schedule == "whole-arm";
    // Every log checked before the work; each is read again for its run.
    auto read = [&](const std::string& p) {
      io::TorqueLog l = loop.joints_of(log_flags.read(p, loop.spec().rate_hz(), "the model's"), p);
      loop.check_labelled(l, p, "mining");
      return l;
    };
    log_flags.for_loop = true; // --hold-nan: the loop holds them and reports sensor faults
    for (const auto& p : logs) read(p);
    std::vector<data::HardExample> all;
    std::size_t false_alarms = 0, missed = 0;
    for (std::size_t i = 0; i < logs.size(); ++i) {
      const io::TorqueLog l = read(logs[i]);
      const registry::LoopRun r = loop.run(l, loop.members, cfg, false);
      const rt::LoopTrace t{l.time_ms, l.label, r.cls, r.p_collision, loop.spec().period_ms};
      const auto hard =
          data::mine_hard_examples(t, loop.spec(), l.joint_ids, whole_arm, rules, logs[i]);
      std::size_t fa = 0;
      for (const auto& h : hard) fa += h.kind == data::HardKind::false_alarm;
      std::printf("%zu/%zu %s: false_alarm_windows=%zu missed_windows=%zu\n", i + 1, logs.size(),
                  logs[i].c_str(), fa, hard.size() - fa);
      std::fflush(stdout);
      false_alarms += fa, missed += hard.size() - fa;
      all.insert(all.end(), hard.begin(), hard.end());
    }
    data::write_hard_examples(out, all);
    std::printf("hard_examples=%zu false_alarm_windows=%zu missed_windows=%zu logs=%zu\n",
                all.size(), false_alarms, missed, logs.size());
    std::printf("wrote %s\n", out.c_str());
  } catch (const std::exception& e) {
    std::cerr << "cacc-mine: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
