// cacc-spectrogram: the thesis's spectrogram images of one joint of a torque log, one per ms.
//   cacc-spectrogram --log LOG.h5 --joint J --start MS --end MS --out DIR
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/dsp/thesis_tensor.hpp"
#include "cacc/image/io.hpp"
#include "common/flags.hpp"
#include "common/log_options.hpp"
#include "common/staging.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"cacc-spectrogram: write the thesis's 573x420 spectrogram PNG for every ms of a "
               "joint's torque"};
  std::string log_path, out;
  int joint = 0;
  std::int64_t start = 0, end = 0;
  cacc::apps::LogFlags log_flags;
  app.add_option("--log", log_path, "torque log (HDF5, docs/log-format.md)")->required();
  app.add_option("--joint", joint, "joint id (from the log's joint_ids)")->required();
  app.add_option("--start", start, "first decision point, ms")->required();
  app.add_option("--end", end, "end (exclusive), ms")->required();
  app.add_option("--out", out, "output directory")->required();
  log_flags.add(app);
  app.footer(
      "Example:\n  cacc-spectrogram --log sim3.h5 --joint 2 --start 17900 --end 18000 --out spec/");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    const auto log = log_flags.read(log_path);
    const std::size_t col = log.column(joint);
    if (end <= start) throw cacc::Error("--end must be after --start");
    const cacc::data::WindowSpec spec;
    const auto [lo, hi] = cacc::data::window_range(log, spec);
    if (start < lo || end - 1 > hi)
      throw cacc::Error("time range " + std::to_string(start) + "-" + std::to_string(end) +
                        " ms is outside the log: windows exist for " + std::to_string(lo) + "-" +
                        std::to_string(hi + 1) + " ms");
    // Staged: a failure or a kill midway leaves no partial set of images in --out.
    cacc::apps::Staging st(out);
    cacc::dsp::ThesisTensor t;
    std::vector<double> w(std::size_t(spec.length));
    std::vector<float> scratch(t.size());
    cv::Mat rgba(cacc::dsp::thesis_image::height, cacc::dsp::thesis_image::width, CV_8UC4);
    for (std::int64_t ms = start; ms < end; ++ms) {
      cacc::data::window_at(log, col, ms, spec, w);
      t.compute(w, scratch.data());
      cacc::dsp::thesis_image::render_rgba(t.indices().data(), rgba.ptr<std::uint8_t>(0));
      cacc::image::write_png(st.path(cacc::data::window_file_name(joint, ms)), rgba);
      if ((ms - start) % 500 == 499)
        std::cerr << "  " << (ms - start + 1) << "/" << (end - start) << " images\r";
    }
    st.commit();
    std::cout << "wrote " << (end - start) << " images to " << out << "\n";
  } catch (const std::exception& e) {
    std::cerr << "cacc-spectrogram: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
