// cacc-threshold: the thesis's pixel-threshold baseline (Table 3.1) on a thesis-format dataset,
// printed as its Table 3.2.
//   cacc-threshold --dataset DIR [--split Train|Test|Predict]
#include "cacc/baseline/pixel_threshold.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/image/io.hpp"
#include "common/flags.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

using namespace cacc;

int main(int argc, char** argv) {
  CLI::App app{"cacc-threshold: the thesis's pixel-threshold classifier (grayscale of one pixel of "
               "the 573x420 spectrogram against fixed ranges), per true class, as Table 3.2"};
  std::string dataset, split = "Train";
  app.add_option("--dataset", dataset, "dataset directory in the thesis format")->required();
  app.add_option("--split", split, "Train | Test | Predict")
      ->check(CLI::IsMember({"Train", "Test", "Predict"}))
      ->capture_default_str();
  app.footer("Example:\n  cacc-threshold --dataset ../shared/thesis-data --split Train");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    const auto ds = data::read_thesis_dataset(dataset, split, false);
    const std::size_t classes = ds.class_names.size();
    if (classes != 3)
      throw Error(dataset + ": the thresholds know 3 classes, labels.csv has " +
                  std::to_string(classes));
    // count[pixel][true class][predicted class incl. Unknown]
    std::size_t count[3][3][4] = {};
    std::size_t per_class[3] = {};
    for (const auto& s : ds.samples) {
      const cv::Mat rgb = image::load_rgb(s.path);
      if (rgb.cols <= 280 || rgb.rows <= 400)
        throw Error(s.path + ": " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                    " pixels; the thresholds read pixels up to (280, 400) of the 573x420 image");
      ++per_class[s.class_id];
      for (int p = 0; p < 3; ++p) {
        const auto [x, y] = baseline::threshold_pixels[std::size_t(p)];
        const cv::Vec3b v = rgb.at<cv::Vec3b>(y, x);
        ++count[p][s.class_id]
               [baseline::classify_threshold(p, baseline::grayscale(v[0], v[1], v[2]))];
      }
    }
    std::printf("cacc-threshold: %s, split %s, %zu images\n", dataset.c_str(), split.c_str(),
                ds.samples.size());
    const char* names[4] = {"No Contact", "Contact", "Collision", "Unknown"};
    for (int p = 0; p < 3; ++p) {
      const auto [x, y] = baseline::threshold_pixels[std::size_t(p)];
      std::printf("\npixel %d (%d, %d)\n%-12s %10s %10s %10s %10s\n", p + 1, x, y, "true class",
                  names[0], names[1], names[2], names[3]);
      double sum = 0;
      int present = 0;
      for (int c = 0; c < 3; ++c) {
        if (per_class[c] == 0) continue;
        std::printf("%-12s", names[c]);
        for (int k = 0; k < 4; ++k)
          std::printf(" %9.1f%%", 100.0 * double(count[p][c][k]) / double(per_class[c]));
        std::printf("\n");
        sum += 100.0 * double(count[p][c][c]) / double(per_class[c]), ++present;
      }
      std::printf("pixel %d average accuracy: %.1f %%\n", p + 1, present ? sum / present : 0.0);
    }
  } catch (const std::exception& e) {
    std::cerr << "cacc-threshold: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
