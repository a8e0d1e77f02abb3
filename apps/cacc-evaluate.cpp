// cacc-evaluate: a model on a dataset split: classification report, confusion matrix, accuracy.
//   cacc-evaluate --model M.h5 --dataset DIR --split Test|Predict|Train [--out DIR]
#include "cacc/data/tensor_dataset.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/data/thesis_images.hpp"
#include "cacc/dsp/preprocess.hpp"
#include "cacc/image/io.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/plot/confusion.hpp"
#include "cacc/registry/networks.hpp"
#include "cacc/train/metrics.hpp"
#include "common/default_model.hpp"
#include "common/flags.hpp"
#include "common/json_report.hpp"
#include "common/staging.hpp"

#include <CLI/CLI.hpp>

#include <cmath>

#include <filesystem>
#include <iostream>

using namespace cacc;

int main(int argc, char** argv) {
  CLI::App app{"cacc-evaluate: score a model on a dataset split"};
  std::string model, dataset, split = "Test", out = "evaluation";
  app.add_option("--model", model,
                 "model file (default for a thesis-format directory: the shipped image model, "
                 "models/default-image.h5)");
  app.add_option("--dataset", dataset, "dataset directory (thesis format) or .h5 tensor file")
      ->required();
  app.add_option("--split", split, "Test | Predict | Train")
      ->check(CLI::IsMember({"Test", "Predict", "Train"}))
      ->capture_default_str();
  app.add_option("--out", out, "directory for report.txt and confusion.png")->capture_default_str();
  bool json = false;
  app.add_flag("--json", json,
               "print the results as one JSON object (accuracy, per-class precision, recall, "
               "f1 and support, the confusion matrix) instead of the report");
  bool no_cache = false;
  app.add_flag("--no-cache", no_cache,
               "decode a thesis-format dataset's images again, without reading or writing the "
               "decoded-input cache ($CACC_CACHE_DIR, else ~/.cache/cacc)");
  int threads = 1;
  apps::threads_flag(app, threads, "threads the samples are split over");
  app.footer("Example:\n  cacc-evaluate --dataset ../shared/thesis-data --split Train");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    if (model.empty()) {
      if (!std::filesystem::is_directory(dataset))
        throw Error("--model is needed for a tensor dataset (" + dataset +
                    "); the shipped image model is the default for thesis-format directories");
      model = apps::default_image_model();
    }
    auto loaded = registry::load_network(model, threads);
    auto& net = *loaded.net;
    const ModelRecipe& recipe = loaded.recipe;
    std::vector<float> x;
    std::vector<std::uint8_t> y;
    std::vector<std::string> names;
    if (std::filesystem::is_regular_file(dataset)) {
      const auto t = data::read_tensor_dataset(dataset);
      const std::uint8_t want = split == "Train" ? 0 : split == "Test" ? 1 : 2;
      if (!(t.shape == net.input_shape()))
        throw Error(dataset + ": samples are " + t.shape.str() + ", the model takes " +
                    net.input_shape().str());
      if (recipe.representation != t.representation)
        throw Error(dataset + ": representation '" + t.representation +
                    "', the model was trained on '" + recipe.representation + "'");
      const data::WindowSpec& spec = recipe.window;
      if (std::abs(t.sample_rate_hz - spec.rate_hz()) > 1e-6 * spec.rate_hz())
        throw Error(dataset + ": its windows are of logs at " + data::rate_str(t.sample_rate_hz) +
                    ", the model's at " + data::rate_str(spec.rate_hz()));
      if (const int lead = spec.lead_ms(); t.window_lead != lead)
        throw Error(dataset + ": its windows lead their decision point by " +
                    std::to_string(t.window_lead) + " ms, the model's by " + std::to_string(lead) +
                    " ms (cacc-dataset --lead)");
      auto part = t.select(want);
      x = std::move(part.x), y = std::move(part.y);
      names = t.class_names;
    } else {
      const auto ds = data::read_thesis_dataset(dataset, split, false);
      const auto& pp = recipe.preprocess;
      auto cache = data::InputCache::standard(!no_cache);
      cache.verbose = !json; // stdout is the JSON object alone
      if (const auto profile = dsp::profile_params_of(recipe.representation)) {
        if (DynShape{1, dsp::profile_bins, profile->channels()} != net.input_shape())
          throw Error(model + ": its representation does not fit its input");
        x = data::load_profiles(ds, *profile, cache); // each image's spectrum profile
      } else {
        if (pp.size != net.input_shape().h)
          throw Error(model + ": its preprocessing does not fit its input");
        x = data::load_tensors(ds, pp, cache);
      }
      for (const auto& s : ds.samples) y.push_back(std::uint8_t(s.class_id));
      names = ds.class_names;
    }
    if (y.empty()) throw Error(dataset + ": split " + split + " has no samples");
    // Labels are class numbers: they mean the model's classes only if the names agree in order
    // (another order reported No Contact as Collision).
    if (names != recipe.classes) {
      const auto list = [](const std::vector<std::string>& v) {
        std::string s;
        for (const auto& c : v) s += (s.empty() ? "" : ", ") + c;
        return "(" + s + ")";
      };
      throw Error(dataset + ": its classes " + list(names) + " are not the model's " +
                  list(recipe.classes) + " in that order (" + model + ")");
    }
    if (names.size() != net.output_size())
      throw Error(dataset + ": " + std::to_string(names.size()) + " classes, the model has " +
                  std::to_string(net.output_size()));
    const std::size_t k = net.output_size();
    std::vector<float> probs(y.size() * k);
    net.forward_batch(x, probs);
    std::vector<std::uint8_t> pred(y.size());
    for (std::size_t i = 0; i < y.size(); ++i)
      pred[i] = std::uint8_t(std::max_element(probs.begin() + std::ptrdiff_t(i * k),
                                              probs.begin() + std::ptrdiff_t((i + 1) * k)) -
                             (probs.begin() + std::ptrdiff_t(i * k)));
    const train::Confusion cm(k, y.data(), pred.data(), y.size());
    const std::string report = train::classification_report(cm, names, 4);
    const std::string conf = train::confusion_text(cm, names);
    // Both outputs or neither (report.txt stayed behind when confusion.png failed).
    apps::Staging st(out);
    io::write_text_atomically(st.path("report.txt"), [&](std::ostream& os) {
      os << "model: " << model << " (" << loaded.name << ")\ndataset: " << dataset << " split "
         << split << "\n\n"
         << report << "\n"
         << conf;
    });
    image::write_png(st.path("confusion.png"), plot::plot_confusion(cm, names));
    st.commit();
    if (json) {
      apps::JsonReport jr;
      jr.put("/model", model), jr.put("/network", loaded.name);
      jr.put("/dataset", dataset), jr.put("/split", split);
      jr.put("/samples", y.size()), jr.put("/accuracy", cm.accuracy());
      jr.put("/classes", names);
      double macro[3] = {0, 0, 0}, weighted[3] = {0, 0, 0};
      for (std::size_t c = 0; c < k; ++c) {
        const std::string at = "/per_class/" + std::to_string(c);
        const double v[3] = {cm.precision(c), cm.recall(c), cm.f1(c)};
        jr.put(at + "/class", names[c]);
        jr.put(at + "/precision", v[0]), jr.put(at + "/recall", v[1]), jr.put(at + "/f1", v[2]);
        jr.put(at + "/support", cm.support(c));
        for (int m = 0; m < 3; ++m)
          macro[m] += v[m] / double(k),
              weighted[m] += v[m] * double(cm.support(c)) / double(y.size());
        for (std::size_t p = 0; p < k; ++p)
          jr.put("/confusion/" + std::to_string(c) + "/" + std::to_string(p), cm.at(c, p));
      }
      const char* what[3] = {"precision", "recall", "f1"};
      for (int m = 0; m < 3; ++m)
        jr.put(std::string("/macro_avg/") + what[m], macro[m]),
            jr.put(std::string("/weighted_avg/") + what[m], weighted[m]);
      jr.put("/outputs/report", out + "/report.txt");
      jr.put("/outputs/confusion_png", out + "/confusion.png");
      std::fputs(jr.dump().c_str(), stdout);
    } else {
      std::cout << report << "\n"
                << conf << "\nwrote " << out << "/report.txt and " << out << "/confusion.png\n";
      std::printf("accuracy: %.4f\n", cm.accuracy());
    }
  } catch (const std::exception& e) {
    std::cerr << "cacc-evaluate: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
