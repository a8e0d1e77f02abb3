// Datasets in the thesis format and leak-free splits; the real thesis set when it is present.
#define BOOST_TEST_MODULE data
#include "cacc/data.hpp"
#include "cacc/image.hpp"

#include "common/files.hpp"
#include "thesis_data.hpp"

#include "error_of.hpp"

#include <boost/test/unit_test.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

using namespace cacc;
namespace fs = std::filesystem;

namespace {
const std::string thesis = CACC_THESIS_DATA;
using test::needs_thesis_data;

using test::TempDir;

/// A tiny valid dataset: two classes, 8x6 PNGs.
void make_tiny(const TempDir& d) {
  d.write("labels.csv", "ClassId;Label\n0;No Contact\n1;Collision\n");
  cv::Mat img(6, 8, CV_8UC3, cv::Scalar(10, 200, 30));
  std::string csv = "Width;Height;ClassId;Path\n";
  for (int i = 0; i < 4; ++i) {
    const std::string f =
        "Train/" + std::to_string(i % 2) + "/" + cacc::data::window_file_name(11, 100 + i);
    fs::create_directories((d.path / f).parent_path());
    image::write_png((d.path / f).string(), img);
    csv += "8;6;" + std::to_string(i % 2) + ";" + f + "\n";
  }
  d.write("Train.csv", csv);
}

using test::error_of;
bool has(const std::string& s, const std::string& p) { return s.find(p) != s.npos; }
} // namespace

BOOST_AUTO_TEST_SUITE(datasets)

BOOST_AUTO_TEST_CASE(window_names) {
  auto w = cacc::data::parse_window_name("Train/2/window_tau_ext_17_spec_15900_2.png");
  BOOST_TEST_REQUIRE(w.has_value());
  BOOST_TEST(w->joint == 17);
  BOOST_TEST(w->ms == 15900);
  BOOST_TEST(w->recording == 2);
  BOOST_TEST(!cacc::data::parse_window_name("cat.png").has_value());
  // Digits beyond the field's range (an int joint): no window name, not an exception.
  BOOST_TEST(!cacc::data::parse_window_name("window_tau_ext_99999999999_spec_1.png").has_value());
  BOOST_TEST(cacc::data::window_file_name(14, 21230) == "window_tau_ext_14_spec_21230.png");
}

// Windows are 100 ms at any rate whose period is a whole number of ms dividing 100: at 500 Hz,
// 50 samples 2 ms apart, the decision point a sample; a gap or a rate in between is refused.
BOOST_AUTO_TEST_CASE(windows_at_500_hz) {
  namespace d = cacc::data;
  BOOST_TEST(d::window_period_ms(1000) == 1);
  BOOST_TEST(d::window_period_ms(500) == 2);
  BOOST_TEST(d::window_period_ms(250) == 4);
  BOOST_TEST(d::window_period_ms(300) == 0); // 3.33 ms
  BOOST_TEST(d::window_period_ms(125) == 0); // 8 ms does not divide 100
  BOOST_TEST(d::window_period_ms(2000) == 0);
  const auto s = d::window_spec_at(500, 90, "x");
  BOOST_TEST(s.length == 50);
  BOOST_TEST(s.lead == 45);
  BOOST_TEST(s.tail_ms() == 8); // samples at +2, +4, +6, +8 ms after the decision point
  BOOST_TEST(has(error_of([] { d::window_spec_at(500, 45, "x.h5"); }),
                 "x.h5: a window lead of 45 ms is not a whole number of samples"));
  const auto log_rate = error_of([] { d::window_spec_at(300, 50, "x.h5"); });
  BOOST_TEST(has(log_rate, "x.h5: 300 Hz is no rate"));
  BOOST_TEST(has(log_rate, "; resample the log: cacc-convert --resample-hz 1000"));
  // The metadata of a model trained at 500 Hz, and of one from before rates were recorded.
  const auto m =
      cacc::recipe_of({{"sample_rate_hz", "500"}, {"window_lead", "50"}}, {}, "m.h5").window;
  BOOST_TEST(m.period_ms == 2);
  BOOST_TEST(m.lead == 25);
  BOOST_TEST(cacc::recipe_of({}, {}, "m.h5").window.length == 100);
  // A model's recorded rate is no log to resample.
  const auto model_rate = error_of([] {
    cacc::recipe_of({{"sample_rate_hz", "333"}}, {}, "m.h5");
  });
  BOOST_TEST(has(model_rate, "m.h5: sample_rate_hz 333 is no rate"));
  BOOST_TEST(!has(model_rate, "resample"));

  io::TorqueLog log;
  log.sample_rate_hz = 500;
  log.joint_ids = {1};
  log.joint_names = {"a"};
  for (int i = 0; i < 200; ++i) log.time_ms.push_back(2 * i), log.tau.push_back(i);
  const auto [first, last] = d::window_range(log, s);
  BOOST_TEST(first == 90); // 45 samples before it: 0 .. 88
  BOOST_TEST(last == 398 - 8);
  std::vector<double> w(50);
  d::window_at(log, 0, 100, s, w);
  BOOST_TEST(w.front() == 5.0); // the sample at 10 ms
  BOOST_TEST(w.back() == 54.0); // ... at 108 ms
  // A gap inside the window (the samples at 120 and 122 ms missing).
  log.time_ms.erase(log.time_ms.begin() + 60, log.time_ms.begin() + 62);
  log.tau.erase(log.tau.begin() + 60, log.tau.begin() + 62);
  BOOST_TEST(has(error_of([&] { d::window_at(log, 0, 190, s, w); }),
                 "the window for 190 ms needs samples from 100 to 198 ms every 2 ms"));
  BOOST_TEST(has(error_of([&] { d::check_rate(log, "a.h5", 1000); }),
                 "a.h5: sampled at 500 Hz, but cacc's windows and models are 100 samples at 1000 "
                 "Hz"));
  BOOST_TEST(error_of([&] { d::check_rate(log, "a.h5", 500, "the model's"); }).empty());
}

BOOST_AUTO_TEST_CASE(runs_and_grouped_folds_never_split_a_run) {
  cacc::data::Dataset d;
  d.class_names = {"a", "b"};
  // joint 11: ms 0-9 class 0, ms 10-19 class 1; joint 12: ms 0-9 class 0 (another run); a gap.
  for (int ms = 0; ms < 20; ++ms) d.samples.push_back({"", ms < 10 ? 0 : 1, 0, 0, {11, ms, 0}});
  for (int ms = 0; ms < 10; ++ms) d.samples.push_back({"", 0, 0, 0, {12, ms, 0}});
  for (int ms = 50; ms < 55; ++ms) d.samples.push_back({"", 1, 0, 0, {12, ms, 0}});
  const auto run = cacc::data::run_ids(d);
  BOOST_TEST(std::set<int>(run.begin(), run.end()).size() == 4u);
  BOOST_TEST(run[0] == run[9]);
  BOOST_TEST(run[9] != run[10]);
  const auto fold = cacc::data::grouped_folds(d, 2);
  for (std::size_t i = 0; i < d.samples.size(); ++i)
    for (std::size_t j = 0; j < d.samples.size(); ++j)
      if (run[i] == run[j]) BOOST_TEST(fold[i] == fold[j]);
  const auto jf = cacc::data::joint_folds(d);
  BOOST_TEST(jf.front() == 0);
  BOOST_TEST(jf.back() == 1);
}

// Leave-pair-out and leave-one-run-out folds of a hand-made set: joints 12 and 11 with classes
// 0, 2 and 1 in the order below; the folds are the sorted (joint, class) pairs and run ids.
BOOST_AUTO_TEST_CASE(pair_and_run_folds_hold_out_one_pair_or_run_each) {
  const std::vector<int> joint = {12, 12, 11, 11, 12, 11, 12};
  const std::vector<std::uint8_t> y = {0, 0, 2, 1, 2, 2, 0};
  std::vector<std::pair<int, int>> pairs;
  const auto f = cacc::data::pair_folds(joint, y, &pairs);
  // pairs sorted: (11,1) (11,2) (12,0) (12,2)
  BOOST_TEST((pairs == std::vector<std::pair<int, int>>{{11, 1}, {11, 2}, {12, 0}, {12, 2}}));
  BOOST_TEST((f == std::vector<int>{2, 2, 1, 0, 3, 1, 2}));
  BOOST_CHECK_THROW(cacc::data::pair_folds({1, 2}, {0}, nullptr), cacc::Error);
  std::vector<std::int64_t> groups;
  const auto g = cacc::data::group_folds({40, 7, 40, 9, 7}, &groups);
  BOOST_TEST((groups == std::vector<std::int64_t>{7, 9, 40}));
  BOOST_TEST((g == std::vector<int>{2, 0, 2, 1, 0}));
}

BOOST_AUTO_TEST_CASE(reads_a_tiny_dataset_and_its_images) {
  TempDir d;
  make_tiny(d);
  const auto ds = cacc::data::read_thesis_dataset(d.str());
  BOOST_TEST(ds.samples.size() == 4u);
  BOOST_TEST(ds.class_names[1] == "Collision");
  const auto x = data::load_tensors(ds, dsp::PreprocessParams{4, false, 40, 2});
  BOOST_TEST(x.size() == 4u * 4 * 4 * 3);
  BOOST_TEST(std::abs(x[1] - 200.0f / 255) < 1e-6f); // RGB order kept
}

// The input cache gives back exactly what decoding gives, decodes again when an image, the set
// of images or the recipe changes, keeps `keep` entries, and is never a reason to fail.
BOOST_AUTO_TEST_CASE(decoded_inputs_are_cached_until_an_image_or_the_recipe_changes) {
  TempDir d, c;
  make_tiny(d);
  const dsp::PreprocessParams pp{4, false, 40, 2};
  data::InputCache cache{c / "cache", 2, false};
  int decoded = 0;
  auto load = [&](const data::Dataset& ds, const std::string& recipe) {
    return data::cached_inputs(ds, recipe, 48, cache, [&] {
      ++decoded;
      return data::load_tensors(ds, pp);
    });
  };
  auto entries = [&] {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(cache.dir)) n += e.path().extension() == ".h5";
    return n;
  };
  auto ds = data::read_thesis_dataset(d.str());
  const auto reference = data::load_tensors(ds, pp);
  BOOST_TEST(load(ds, "a") == reference); // decoded, then written
  BOOST_TEST(decoded == 1);
  BOOST_TEST(load(ds, "a") == reference); // read back
  BOOST_TEST(decoded == 1);
  load(ds, "c"); // another recipe, another entry
  BOOST_TEST(decoded == 2);
  BOOST_TEST(entries() == 2u);
  BOOST_TEST(load(ds, "a") == reference); // "a" used last, "c" least recently
  load(ds, "b");                          // a third entry: the least recently used goes
  BOOST_TEST(decoded == 3);
  BOOST_TEST(entries() == 2u);
  BOOST_TEST(load(ds, "a") == reference); // "a" stayed
  BOOST_TEST(decoded == 3);
  load(ds, "c"); // "c" did not
  BOOST_TEST(decoded == 4);
  BOOST_TEST(data::load_tensors(ds, pp, cache) == reference); // the programs' entry point
  BOOST_TEST(data::load_tensors(ds, pp, cache) == reference);
  // An image rewritten in place: another size and time, so decoded again, with its new pixels.
  const std::string first = ds.samples[0].path;
  image::write_png(first, cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  fs::last_write_time(first, fs::last_write_time(first) + std::chrono::seconds(5));
  const auto changed = load(ds, "a");
  BOOST_TEST(decoded == 5);
  BOOST_TEST(std::abs(changed[1] - 2.0f / 255) < 1e-6f);
  // One image fewer: another entry.
  ds.samples.pop_back();
  BOOST_TEST(load(ds, "a").size() == 3u * 48);
  BOOST_TEST(decoded == 6);

  // A corrupt entry is a warning and a decode, not an error; so is a cache that cannot be written.
  ds = data::read_thesis_dataset(d.str());
  for (const auto& e : fs::directory_iterator(cache.dir)) std::ofstream(e.path()) << "garbage";
  BOOST_TEST(load(ds, "a") == data::load_tensors(ds, pp));
  BOOST_TEST(decoded == 7);
  BOOST_TEST(load(ds, "a") == data::load_tensors(ds, pp)); // and it was written again
  BOOST_TEST(decoded == 7);
  d.write("not-a-dir", "x");
  cache.dir = d / "not-a-dir";
  BOOST_TEST(load(ds, "a") == data::load_tensors(ds, pp));
  BOOST_TEST(load(ds, "a") == data::load_tensors(ds, pp));
  BOOST_TEST(decoded == 9);
  cache.dir.clear(); // no cache: decoded every time
  load(ds, "a");
  BOOST_TEST(decoded == 10);
  // A bad image is still an error, cache or not.
  cache.dir = c / "cache";
  d.write("Train/0/" + data::window_file_name(11, 100), "not a png");
  BOOST_TEST(has(error_of([&] { data::load_tensors(ds, pp, cache); }), "not a readable image"));
}

// An entry edited after it was written (its rows reordered, the audit's case: 0.822 -> 0.322
// with no warning) is caught by its checksum, and one whose checksum was recomputed too by the
// spot check against a fresh decode: both are decoded again, never used.
BOOST_AUTO_TEST_CASE(a_tampered_cache_entry_is_not_used) {
  TempDir d, c;
  make_tiny(d);
  auto ds = data::read_thesis_dataset(d.str());
  for (std::size_t i = 0; i < ds.samples.size(); ++i) // four different images
    image::write_png(ds.samples[i].path,
                     cv::Mat(6, 8, CV_8UC3, cv::Scalar(40.0 * double(i), 9, 9)));
  ds = data::read_thesis_dataset(d.str());
  const dsp::PreprocessParams pp{4, false, 40, 2};
  const data::InputCache cache{c / "cache", 2, false};
  const auto reference = data::load_tensors(ds, pp);
  BOOST_TEST(data::load_tensors(ds, pp, cache) == reference); // written
  std::string entry;
  for (const auto& e : fs::directory_iterator(cache.dir)) entry = e.path().string();
  // Rows rotated by one, written back with the old checksum, then with a recomputed one.
  auto rewrite = [&](bool fix_checksum) {
    std::vector<std::uint8_t> key;
    std::string sum;
    {
      h5::File f = h5::File::open(entry);
      key = h5::read_array<std::uint8_t>(f.id(), "key", entry).data;
      sum = h5::read_string_attr(f.id(), "x_checksum", entry);
    }
    std::vector<float> x(reference.begin() + 48, reference.end());
    x.insert(x.end(), reference.begin(), reference.begin() + 48);
    h5::File f = h5::File::create(entry);
    h5::write_string_attr(f.id(), "format", data::input_cache_format, entry);
    h5::write_numeric_attrs<std::int64_t>(f.id(), "version", {data::input_cache_version}, true,
                                          entry);
    h5::write_string_attr(f.id(), "x_checksum", fix_checksum ? data::input_cache_checksum(x) : sum,
                          entry);
    h5::write_array<std::uint8_t>(f.id(), "key", {key.size()}, key.data(), entry);
    h5::write_array<float>(f.id(), "x", {4, 48}, x.data(), entry);
    f.close();
  };
  for (bool fix : {false, true}) {
    rewrite(fix);
    BOOST_TEST(data::load_tensors(ds, pp, cache) == reference, "checksum fixed: " << fix);
    BOOST_TEST(data::load_tensors(ds, pp, cache) == reference); // (written again, and good)
  }
  // What the checks say (on stderr, as a warning): the entry and what failed.
  rewrite(false);
  const std::string key = data::input_cache_key(ds, "tensor " + dsp::to_string(pp));
  BOOST_TEST(has(error_of([&] { data::detail::read_cache_entry(entry, key, 4, 48); }),
                 ": /x does not match its checksum (changed after it was written)"));
  BOOST_TEST(data::detail::spot_check_rows(4, 0x500000003ull) ==
             (std::vector<std::size_t>{0, 2, 3, 1}));
}

BOOST_AUTO_TEST_CASE(bad_datasets_name_file_and_line) {
  TempDir d;
  make_tiny(d);
  auto read = [&] { cacc::data::read_thesis_dataset(d.str()); };
  const std::string good = "Width;Height;ClassId;Path\n8;6;0;Train/0/" +
                           cacc::data::window_file_name(11, 100) + "\n8;6;1;Train/1/" +
                           cacc::data::window_file_name(11, 101) + "\n";
  d.write("Train.csv", good + "8;6;7;Train/0/" + cacc::data::window_file_name(11, 100) + "\n");
  BOOST_TEST(has(error_of(read), "Train.csv line 4: unknown class id 7"));
  d.write("Train.csv", good + "8;6;0;Train/0/gone.png\n");
  BOOST_TEST(has(error_of(read), "Train.csv line 4: Train/0/gone.png: no such file"));
  // Rows naming files outside the dataset, existing ones too (the audit's ../x.png was read).
  d.write("x.png", "x");
  for (const std::string& outside :
       {"Train/../../" + fs::path(d.str()).filename().string() + "/x.png",
        std::string("/etc/passwd"), std::string("../x.png")}) {
    d.write("Train.csv", good + "8;6;0;" + outside + "\n");
    BOOST_TEST(has(error_of(read), "line 4: " + outside +
                                       ": a path outside the dataset (absolute, or up through ..) "
                                       "is refused"),
               outside);
  }
  d.write("Train.csv", "Width;Height;ClassId;Path\n8;6;0;Train/0/" +
                           cacc::data::window_file_name(11, 100) + "\n");
  BOOST_TEST(has(error_of(read), "class 1 (Collision) has no samples"));
  d.write("Train.csv", "nonsense\n");
  BOOST_TEST(has(error_of(read), "line 1: expected a header"));
  // A width of 0 meant "no size" to the image check, which was then skipped.
  for (const char* size : {"0;6", "-573;420", "8;0"}) {
    d.write("Train.csv",
            good + size + ";0;Train/0/" + cacc::data::window_file_name(11, 100) + "\n");
    BOOST_TEST(has(error_of(read), "line 4: image size"), size);
  }
  d.write("Train.csv", good + "x;6;0;Train/0/" + cacc::data::window_file_name(11, 100) + "\n");
  BOOST_TEST(has(error_of(read), "line 4: 'x' is not an integer"));
  BOOST_TEST(has(error_of([&] { cacc::data::read_thesis_dataset(d.str(), "Test"); }),
                 "Test.csv: cannot open"));
  // An image of another size than its row says, and a corrupt image.
  d.write("Train.csv", "Width;Height;ClassId;Path\n9;6;0;Train/0/" +
                           cacc::data::window_file_name(11, 100) + "\n8;6;1;Train/1/" +
                           cacc::data::window_file_name(11, 101) + "\n");
  const auto ds = cacc::data::read_thesis_dataset(d.str());
  BOOST_TEST(
      has(error_of([&] { data::load_tensors(ds, {}); }), "image is 8x6, its CSV row says 9x6"));
  d.write("Train/0/" + cacc::data::window_file_name(11, 100), "not a png");
  BOOST_TEST(has(error_of([&] { data::load_tensors(ds, {}); }), "not a readable image"));
}

BOOST_AUTO_TEST_CASE(bad_tensor_datasets_are_refused_naming_the_file) {
  TempDir d;
  data::TensorDataset t;
  t.class_names = {"No Contact", "Contact", "Collision"};
  t.representation = "profile";
  t.shape = DynShape{1, 4, 2};
  for (int i = 0; i < 3; ++i) {
    t.x.insert(t.x.end(), 8, 0.5f);
    t.y.push_back(std::uint8_t(i)), t.split.push_back(0), t.joint.push_back(11);
    t.log.push_back(0), t.ms.push_back(100 * i), t.group.push_back(i);
  }
  const std::string path = d / "t.h5";
  data::write_tensor_dataset(path, t);
  BOOST_TEST(data::read_tensor_dataset(path).y.size() == 3u);
  // One attribute or column rewritten in place at a time.
  auto with = [&](const std::function<void(hid_t)>& edit) {
    data::write_tensor_dataset(path, t);
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    edit(f.get());
    f = h5::Handle();
    return error_of([&] { data::read_tensor_dataset(path); });
  };
  auto set_attr = [](hid_t f, const char* name, std::int64_t v) {
    H5Adelete(f, name);
    h5::write_numeric_attrs<std::int64_t>(f, name, {v}, true, "");
  };
  BOOST_TEST(has(with([&](hid_t f) { set_attr(f, "version", 7); }),
                 "t.h5: tensor dataset version 7, this cacc reads version 1"));
  BOOST_TEST(has(with([&](hid_t f) { set_attr(f, "window_lead", 100); }),
                 "t.h5: window_lead 100 is not in [0, 100)"));
  BOOST_TEST(has(with([&](hid_t f) { set_attr(f, "sample_rate_hz", 300); }),
                 "t.h5: sample_rate_hz 300 is no rate cacc cuts windows at"));
  BOOST_TEST(has(with([&](hid_t f) {
                   set_attr(f, "sample_rate_hz", 500);
                   set_attr(f, "window_lead", 45);
                 }),
                 "t.h5: a window lead of 45 ms is not a whole number of samples"));
  BOOST_TEST(has(with([&](hid_t f) {
                   const std::vector<std::uint8_t> split = {0, 9, 1};
                   H5Ldelete(f, "split", H5P_DEFAULT);
                   h5::write_array<std::uint8_t>(f, "split", {3}, split.data(), "");
                 }),
                 "t.h5: split value 9 is not 0 (Train), 1 (Test) or 2 (Predict)"));
}

BOOST_AUTO_TEST_CASE(thesis_training_set, *needs_thesis_data()) {
  const auto d = cacc::data::read_thesis_dataset(thesis);
  BOOST_TEST(d.samples.size() == 3402u);
  BOOST_TEST(d.class_counts() == (std::vector<std::size_t>{1134, 1134, 1134}));
  BOOST_TEST(d.class_names[2] == "Collision");
  // The runs the dataset's README counts.
  const auto run = cacc::data::run_ids(d);
  std::vector<std::set<int>> per_class(3);
  for (std::size_t i = 0; i < run.size(); ++i)
    per_class[std::size_t(d.samples[i].class_id)].insert(run[i]);
  BOOST_TEST(per_class[0].size() == 6u);
  BOOST_TEST(per_class[1].size() == 14u);
  BOOST_TEST(per_class[2].size() == 28u);
  // Grouped 5-fold: every fold holds every class; no run crosses folds.
  const auto fold = cacc::data::grouped_folds(d, 5);
  std::vector<std::vector<int>> count(5, std::vector<int>(3, 0));
  for (std::size_t i = 0; i < fold.size(); ++i)
    ++count[std::size_t(fold[i])][std::size_t(d.samples[i].class_id)];
  for (const auto& f : count)
    for (int c : f) BOOST_TEST(c > 0);
}

/// A silent 3-joint log of 1 000 samples at 1 kHz labelled label(i).
template <class Label>
io::TorqueLog three_joint_log(Label label) {
  io::TorqueLog log;
  log.joint_ids = {1, 2, 3};
  log.joint_names = {"j1", "j2", "j3"};
  log.tau.assign(1000 * 3, 0.0);
  for (std::size_t i = 0; i < 1000; ++i)
    log.time_ms.push_back(std::int64_t(i)), log.label.push_back(std::uint8_t(label(i)));
  return log;
}

// A hand-built 3-joint log: samples 300-339 a collision on link 1 (0-based: felt by joints 0 and
// 1 only), samples 600-639 one on link 1 during a contact (label 3).
BOOST_AUTO_TEST_CASE(collisions_labelled_only_on_the_joints_that_feel_them) {
  io::TorqueLog log = three_joint_log([](std::size_t i) {
    return i >= 300 && i < 340 ? 2 : i >= 550 && i < 700 ? (i >= 600 && i < 640 ? 3 : 1) : 0;
  });
  log.events = {{300, 340, 2, 1, 80.0, "collision"}, {600, 640, 3, 1, 60.0, "collision"}};
  data::LogDatasetOptions o;
  o.split_by_log = true, o.test_fraction = 0;
  o.label_by_link = true;
  std::map<std::pair<std::size_t, std::int64_t>, int> y;
  for (const auto& w : data::enumerate_windows({log}, o)) y[{w.col, w.ms}] = w.label;
  BOOST_TEST(y.at({0, 320}) == 2);
  BOOST_TEST(y.at({1, 320}) == 2);
  BOOST_TEST(y.at({2, 320}) == 0); // past the link: nothing to feel
  BOOST_TEST(y.at({1, 620}) == 3);
  BOOST_TEST(y.at({2, 620}) == 1); // the contact it does feel
  BOOST_TEST(y.at({2, 500}) == 0);
  BOOST_TEST(y.at({2, 560}) == 1);
  o.label_by_link = false; // the arm's label on every joint
  for (const auto& w : data::enumerate_windows({log}, o)) y[{w.col, w.ms}] = w.label;
  BOOST_TEST(y.at({2, 320}) == 2);
  BOOST_TEST(y.at({2, 620}) == 3);
  // Collisions without links cannot be labelled by link.
  log.events.clear();
  o.label_by_link = true;
  BOOST_TEST(error_of([&] { data::enumerate_windows({log}, o); }).find("no /events") !=
             std::string::npos);
}

// Per-joint labels: joint 0 feels the contact (samples 200-399), joints 0 and 1 the collision
// (600-639); joint 2 feels neither, so its windows during them are left out.
BOOST_AUTO_TEST_CASE(label_by_joint_keeps_the_joints_that_feel_the_event) {
  io::TorqueLog log = three_joint_log([](std::size_t i) {
    return i >= 200 && i < 400 ? 1 : i >= 600 && i < 640 ? 2 : 0;
  });
  log.joint_label.assign(log.tau.size(), 0);
  for (std::size_t i = 0; i < log.samples(); ++i) {
    if (log.label[i] == 1) log.joint_label[i * 3] = 1;
    if (log.label[i] == 2) log.joint_label[i * 3] = log.joint_label[i * 3 + 1] = 2;
  }
  data::LogDatasetOptions o;
  o.split_by_log = true, o.test_fraction = 0, o.label_by_joint = true;
  std::map<std::pair<std::size_t, std::int64_t>, int> y;
  for (const auto& w : data::enumerate_windows({log}, o)) y[{w.col, w.ms}] = w.label;
  BOOST_TEST(y.at({0, 300}) == 1);
  BOOST_TEST(!y.count({1, 300})); // the contact acts, joint 1 does not feel it
  BOOST_TEST(!y.count({2, 300}));
  BOOST_TEST(y.at({0, 620}) == 2);
  BOOST_TEST(y.at({1, 620}) == 2);
  BOOST_TEST(!y.count({2, 620}));
  BOOST_TEST(y.at({2, 500}) == 0); // quiet: every joint
  BOOST_TEST(y.size() == 3 * (log.samples() - 99) - 2 * 200 - 40);
  // Without /joint_label, or together with --label-by-link, it is refused.
  o.label_by_link = true;
  BOOST_TEST(error_of([&] { data::enumerate_windows({log}, o); }).find("choose one") !=
             std::string::npos);
  o.label_by_link = false;
  log.joint_label.clear();
  BOOST_TEST(error_of([&] { data::enumerate_windows({log}, o); }).find("no /joint_label") !=
             std::string::npos);
}

// Whole-arm windows: one per decision point, labelled by the arm, and balanced as such.
BOOST_AUTO_TEST_CASE(whole_arm_windows_are_one_per_decision_point) {
  const io::TorqueLog log =
      three_joint_log([](std::size_t i) { return i >= 300 && i < 340 ? 2 : 0; });
  const std::size_t n = log.samples();
  data::LogDatasetOptions o;
  o.split_by_log = true, o.test_fraction = 0, o.whole_arm = true;
  const auto all = data::enumerate_windows({log}, o);
  BOOST_TEST(all.size() == n - 99); // decision points 50 .. 950, once each
  std::set<std::int64_t> seen;
  for (const auto& w : all) {
    BOOST_TEST_REQUIRE(w.joint == -1);
    BOOST_TEST_REQUIRE(w.col == 0u);
    BOOST_TEST_REQUIRE(int(w.label) == int(log.label[std::size_t(w.ms)]));
    seen.insert(w.ms);
  }
  BOOST_TEST(seen.size() == all.size());
  o.balance = true; // 40 collision points: 40 of each class
  const auto balanced = data::enumerate_windows({log}, o);
  BOOST_TEST(balanced.size() == 80u);
  BOOST_TEST(std::count_if(balanced.begin(), balanced.end(),
                           [](const data::WindowRef& w) { return w.label == 2; }) == 40);
  o.label_by_link = true;
  BOOST_TEST(error_of([&] { data::enumerate_windows({log}, o); }).find("whole-arm") !=
             std::string::npos);
}

// Hard-example mining on a hand-built loop record of a 3-joint log (1 kHz, causal windows: the
// decision point 9 samples before the window's last): a collision labelled at samples 500-539;
// the loop's answers set by hand, so every listed window is known.
BOOST_AUTO_TEST_CASE(mining_lists_false_alarms_away_from_collisions_and_weak_collisions) {
  constexpr int J = 3;
  const std::size_t n = 1000;
  std::vector<std::int64_t> time(n);
  std::vector<std::uint8_t> label(n, 0);
  for (std::size_t i = 0; i < n; ++i) time[i] = std::int64_t(i);
  for (std::size_t i = 500; i < 540; ++i) label[i] = 2;
  // Tick i's window ends at sample i; its decision point is sample i - 9.
  std::vector<std::int8_t> cls(n * J, 0);
  std::vector<float> p(n * J, 0.01f);
  for (std::size_t k = 0; k < J * 99; ++k) cls[k] = -1; // warming up: the first 99 ticks
  auto set = [&](std::size_t decision, int joint, int c, float pc) {
    cls[(decision + 9) * J + std::size_t(joint)] = std::int8_t(c);
    p[(decision + 9) * J + std::size_t(joint)] = pc;
  };
  data::WindowSpec spec; // 100 samples
  spec.lead = 90;        // tail: 9 samples
  for (std::size_t d = 500; d < 540; ++d)
    for (int j = 0; j < J; ++j) set(d, j, 2, 0.99f); // the collision's windows, found
  // By decision point: 191 a confident false alarm on joint 2; 192 one below 0.9; 291 a high
  // probability where argmax is not Collision (the rule reads the argmax too); 400 a false alarm
  // 100 ms before the collision (inside the margin); 800 one 261 ms after its last sample; 510 a
  // weak collision window on joint 1 (0.3).
  set(191, 2, 2, 0.97f);
  set(192, 0, 2, 0.85f);
  set(291, 1, 0, 0.95f);
  set(400, 0, 2, 0.99f);
  set(800, 1, 2, 0.92f);
  set(510, 1, 0, 0.3f);
  const rt::LoopTrace full{time, label, cls, p, 1};
  const std::vector<int> ids = {4, 5, 6};
  data::MiningRules rules;
  const auto hard = data::mine_hard_examples(full, spec, ids, false, rules, "a.h5");
  BOOST_TEST_REQUIRE(hard.size() == 3u);
  BOOST_TEST(hard[0].ms == 191);
  BOOST_TEST(hard[0].joint == 6);
  BOOST_TEST(int(hard[0].label) == 0);
  BOOST_TEST(hard[0].p_collision == 0.97f);
  BOOST_TEST((hard[0].kind == data::HardKind::false_alarm));
  BOOST_TEST(hard[1].ms == 510);
  BOOST_TEST(hard[1].joint == 5);
  BOOST_TEST(int(hard[1].label) == 2);
  BOOST_TEST((hard[1].kind == data::HardKind::missed));
  BOOST_TEST(hard[2].ms == 800);
  BOOST_TEST(hard[2].joint == 5);
  BOOST_TEST(hard[2].log == "a.h5");
  // The thresholds and the margin move the list as they should.
  rules.false_alarm_probability = 0.8f; // 192 joins
  rules.margin_ms = 0;                  // so does 400
  rules.missed_probability = 0.995f;    // so do all 120 collision windows
  BOOST_TEST(data::mine_hard_examples(full, spec, ids, false, rules, "a.h5").size() ==
             4u + 40u * 3u);
  // A whole-arm model: one window a tick, every column of the record the same, joint -1.
  std::vector<std::int8_t> arm_c(n * J, -1);
  std::vector<float> arm_p(n * J, 0.0f);
  for (std::size_t i = 99; i < n; ++i)
    for (int j = 0; j < J; ++j)
      arm_c[i * J + std::size_t(j)] = label[i - 9] ? 2 : 0,
                    arm_p[i * J + std::size_t(j)] = label[i - 9] ? 0.99f : 0.01f;
  for (int j = 0; j < J; ++j)
    arm_c[300 * J + std::size_t(j)] = 2, arm_p[300 * J + std::size_t(j)] = 0.93f;
  const rt::LoopTrace arm{time, label, arm_c, arm_p, 1};
  const auto a = data::mine_hard_examples(arm, spec, {}, true, data::MiningRules{}, "b.h5");
  BOOST_TEST_REQUIRE(a.size() == 1u);
  BOOST_TEST(a[0].ms == 291);
  BOOST_TEST(a[0].joint == -1);
  // A record that does not match its log, and absurd rules, are refused.
  const rt::LoopTrace short_{std::span(time).first(10), label, cls, p, 1};
  BOOST_TEST(has(error_of([&] {
                   data::mine_hard_examples(short_, spec, ids, false, data::MiningRules{}, "c.h5");
                 }),
                 "c.h5: the loop's record and the log differ in length"));
  data::MiningRules bad;
  bad.false_alarm_probability = 0;
  BOOST_TEST(has(error_of([&] { data::check_mining_rules(bad); }), "--false-alarm-probability"));
}

// The list round-trips through its file; a damaged one is refused naming the file and line.
BOOST_AUTO_TEST_CASE(hard_example_lists_round_trip_and_bad_ones_are_refused) {
  TempDir d;
  const std::vector<data::HardExample> list = {
      {"logs/a.h5", 191, 6, 0, 0.97f, data::HardKind::false_alarm},
      {"b.h5", 510, -1, 2, 0.3f, data::HardKind::missed}};
  const std::string path = (d.path / "hard.csv").string();
  data::write_hard_examples(path, list);
  const auto back = data::read_hard_examples(path);
  BOOST_TEST_REQUIRE(back.size() == 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    BOOST_TEST(back[i].log == list[i].log);
    BOOST_TEST(back[i].ms == list[i].ms);
    BOOST_TEST(back[i].joint == list[i].joint);
    BOOST_TEST(back[i].label == list[i].label);
    BOOST_TEST(back[i].p_collision == list[i].p_collision);
    BOOST_TEST((back[i].kind == list[i].kind));
  }
  const std::string head = std::string(data::hard_examples_header) + "\n";
  auto refused = [&](const std::string& text) {
    d.write("bad.csv", text);
    return error_of([&] { data::read_hard_examples((d.path / "bad.csv").string()); });
  };
  BOOST_TEST(has(refused("log;ms\n"), "bad.csv line 1: expected the header"));
  BOOST_TEST(has(refused(head + "a.h5;12x;0;0;0.9;false_alarm\n"),
                 "line 2: decision_ms: '12x' is not an integer"));
  BOOST_TEST(has(refused(head + "a.h5;12;0;7;0.9;false_alarm\n"), "line 2: label 7"));
  BOOST_TEST(has(refused(head + "a.h5;12;0;0;nan;false_alarm\n"),
                 "p_collision: 'nan' is not a finite number"));
  BOOST_TEST(has(refused(head + "a.h5;12;0;0;1.5;false_alarm\n"), "p_collision 1.5 is not 0..1"));
  BOOST_TEST(has(refused(head + "a.h5;12;0;0;0.9;maybe\n"), "kind 'maybe'"));
  BOOST_TEST(has(refused(head + "a.h5;12;0;0\n"), "line 2: expected"));
  BOOST_TEST(has(error_of([&] { data::read_hard_examples((d.path / "none.csv").string()); }),
                 "none.csv: cannot open"));
}

// Hard examples join Train after the sampling, repeated, labelled as every window; those in
// Test are left out (counted) or refused, and a decision point that is no window is refused.
BOOST_AUTO_TEST_CASE(hard_examples_are_added_to_train_again) {
  const io::TorqueLog log =
      three_joint_log([](std::size_t i) { return i >= 300 && i < 340 ? 2 : 0; });
  data::LogDatasetOptions o;
  o.split_by_log = true, o.test_fraction = 0;
  o.max_per_class = 10;
  const auto base = data::enumerate_windows({log}, o);
  BOOST_TEST(base.size() == 2u * 10u); // windows of any joint: 10 of each class
  o.extra = {{0, 700, 2}, {0, 320, -1}};
  o.extra_repeat = 4;
  const auto more = data::enumerate_windows({log}, o);
  BOOST_TEST_REQUIRE(more.size() == base.size() + 4u * (1u + 3u));
  BOOST_TEST(std::equal(base.begin(), base.end(), more.begin(),
                        [](const data::WindowRef& a, const data::WindowRef& b) {
                          return a.ms == b.ms && a.col == b.col;
                        })); // the sampling is unchanged
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& w = more[base.size() + k];
    BOOST_TEST(w.ms == 700);
    BOOST_TEST(w.joint == 2);
    BOOST_TEST(w.col == 1u);
    BOOST_TEST(int(w.label) == 0);
  }
  for (std::size_t k = 4; k < 16; ++k) {
    BOOST_TEST(more[base.size() + k].ms == 320);
    BOOST_TEST(int(more[base.size() + k].label) == 2);
  }
  // Whole-arm: one window a decision point whatever the joint.
  o.whole_arm = true;
  BOOST_TEST(data::enumerate_windows({log}, o).size() == 20u + 4u * 2u);
  o.whole_arm = false;
  // Blocks: the windows of Test are not added.
  o.split_by_log = false, o.block_ms = 400, o.test_fraction = 0.4, o.max_per_class = 0;
  o.extra.clear();
  std::size_t expected_out = 0;
  {
    const auto split = data::enumerate_windows({log}, o);
    std::map<std::int64_t, data::Split> at;
    for (const auto& w : split) at[w.ms] = w.split;
    for (std::int64_t ms = 50; ms <= 950; ms += 10) {
      o.extra.push_back({0, ms, 1});
      expected_out += !at.count(ms) || at.at(ms) != data::Split::train;
    }
    o.extra_repeat = 1;
  }
  BOOST_TEST(expected_out > 0u);
  std::size_t left_out = 0;
  const auto with = data::enumerate_windows({log}, o, &left_out);
  BOOST_TEST(left_out == expected_out);
  BOOST_TEST(has(error_of([&] { data::enumerate_windows({log}, o); }), "Test"));
  o.extra = {{0, 20, -1}}; // before the first decision point (50)
  BOOST_TEST(has(error_of([&] { data::enumerate_windows({log}, o, &left_out); }),
                 "hard example at 20 ms of log 1: no window of the log has this decision point"));
  o.extra = {{0, 500, 9}};
  BOOST_TEST(has(error_of([&] { data::enumerate_windows({log}, o, &left_out); }), "no joint 9"));
  o.extra = {{1, 500, -1}};
  BOOST_TEST(has(error_of([&] { data::enumerate_windows({log}, o, &left_out); }), "no such log"));
}

BOOST_AUTO_TEST_CASE(augmentation) {
  Rng r(1);
  std::vector<float> x(2 * 32 * 32 * 3);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = float((i / 96) % 32) / 31.0f; // rows 0..1
  auto same = x;
  image::augment(same.data(), 2, 32, 32, 3, image::Augment{0, 0, 0, 0}, r);
  BOOST_TEST(same == x); // every transform off: identity
  auto moved = x;
  image::augment(moved.data(), 2, 32, 32, 3, image::Augment{}, r);
  BOOST_TEST(moved != x);
  for (float v : moved) BOOST_TEST_REQUIRE((v >= 0.0f && v <= 1.0f)); // bilinear, replicated border
  // A pure shift by whole pixels moves rows: shift 0.1 of 32 is up to 3.2 pixels.
  auto shifted = x;
  image::augment(shifted.data(), 1, 32, 32, 3, image::Augment{0, 0, 0.1, 0}, r);
  double diff = 0;
  for (std::size_t i = 0; i < 3072; ++i) diff = std::max(diff, double(std::abs(shifted[i] - x[i])));
  BOOST_TEST(diff <= 3.3 / 31.0 + 1e-6);
}

BOOST_AUTO_TEST_SUITE_END()

// Cross-validation's protocol (cacc/data/cross_validation.hpp) with a stand-in for training: the
// "model" predicts the most frequent class of what it was trained on, so every fold's score is
// worked out by hand.
BOOST_AUTO_TEST_SUITE(cross_validation)

struct Toy {
  // joint 1: classes 0 0 0 1; joint 2: 1 1 1 1; joint 3: 2 2 0 0; one run per joint
  std::vector<std::uint8_t> y{0, 0, 0, 1, 1, 1, 1, 1, 2, 2, 0, 0};
  std::vector<std::int64_t> group{10, 10, 10, 10, 20, 20, 20, 20, 30, 30, 30, 30};
  std::vector<int> joint{1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3};
  std::vector<std::string> classes{"NoContact", "Contact", "Collision"};
  data::CvSamples samples() const { return {y, group, joint, classes, "toy.h5"}; }
  std::vector<std::vector<int>> parts; ///< every part the trainer was given
  data::FoldTrainer majority() {
    return [this](int, const std::vector<int>& part) {
      parts.push_back(part);
      std::vector<int> count(3, 0);
      std::size_t held = 0;
      for (std::size_t i = 0; i < y.size(); ++i) {
        if (part[i] == 0) ++count[y[i]];
        held += part[i] == -1;
      }
      const auto c = std::uint8_t(std::max_element(count.begin(), count.end()) - count.begin());
      return std::vector<std::uint8_t>(held, c);
    };
  }
};

BOOST_AUTO_TEST_CASE(leave_one_joint_out_scores_each_fold_by_hand) {
  Toy t;
  std::vector<int> joints;
  const auto scheme = data::joint_scheme(t.samples(), &joints);
  BOOST_TEST(joints == (std::vector<int>{1, 2, 3}));
  BOOST_TEST(scheme.title == "leave-one-joint-out (3 joints)");
  BOOST_TEST(scheme.names[1] == " (joint 2)");
  const auto r = data::cross_validate(scheme, t.y, {}, false, t.majority());
  // joint 1 out: trained on 1 1 1 1 2 2 0 0 -> says 1 -> 1 of 4; joint 2 out: 0 0 0 1 2 2 0 0 ->
  // 0 -> none; joint 3 out: 0 0 0 1 1 1 1 1 -> 1 -> none
  BOOST_TEST(r.folds == (std::vector<double>{0.25, 0.0, 0.0}));
  BOOST_TEST(r.sizes == (std::vector<std::size_t>{4, 4, 4}));
  BOOST_TEST(r.mean == 0.25 / 3, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(r.sd == std::sqrt(1.0 / 48), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(r.pooled == 1.0 / 12, boost::test_tools::tolerance(1e-12));
  for (std::size_t f = 0; f < 3; ++f) // a fold trains on everything but itself
    for (std::size_t i = 0; i < t.y.size(); ++i)
      BOOST_TEST(t.parts[f][i] == (t.joint[i] == joints[f] ? -1 : 0));
}

BOOST_AUTO_TEST_CASE(a_fold_early_stops_on_its_own_training_windows_never_on_the_scored_ones) {
  Toy t;
  const auto scheme = data::pair_scheme(t.samples(), nullptr);
  BOOST_TEST(scheme.names.size() == 5u); // (1,0) (1,1) (2,1) (3,0) (3,2)
  BOOST_TEST(scheme.names[4] == " (joint 3, Collision)");
  const std::vector<int> stop{0, 1, 1, 1, 0, 1, 1, 1, 0, 1, 1, 1}; // 0: the stopping part
  data::cross_validate(scheme, t.y, stop, true, t.majority());
  BOOST_TEST_REQUIRE(t.parts.size() == 5u);
  for (std::size_t f = 0; f < 5; ++f)
    for (std::size_t i = 0; i < t.y.size(); ++i) {
      const int want = scheme.folds[i] == int(f) ? -1 : stop[i] == 0 ? 1 : 0;
      BOOST_TEST(t.parts[f][i] == want, "fold " << f << " sample " << i);
    }
  // Nothing left to train on once the stopping part is taken: it is trained on instead.
  Toy u;
  data::cross_validate(data::run_scheme(u.samples()), u.y, std::vector<int>(12, 0), true,
                       u.majority());
  for (const auto& part : u.parts) BOOST_TEST(std::count(part.begin(), part.end(), 1) == 0);
}

BOOST_AUTO_TEST_CASE(schemes_refuse_what_they_cannot_cut_and_a_wrong_trainer_is_caught) {
  Toy t;
  BOOST_TEST(test::error_of([&] { data::kfold_scheme(t.samples(), 4, false, 1); }) ==
             "--kfold 4: the data has only 3 groups (runs or log blocks)");
  // Runs 10 and 20 (Contact their rarest class) take folds 0 and 1, run 30 (Collision) its own
  // class's least loaded fold, 0 again: 3 folds for 3 groups would leave one empty.
  BOOST_TEST(test::error_of([&] { data::kfold_scheme(t.samples(), 3, false, 1); }) ==
             "--kfold 3: the data's 3 groups (runs or log blocks) fill only 2 folds (each class's "
             "groups are spread over the folds on their own); use --kfold 2 or fewer");
  const auto k = data::kfold_scheme(t.samples(), 2, false, 1);
  BOOST_TEST(k.title == "kfold 2 (grouped folds)");
  for (std::size_t i = 0; i < 12; ++i) // whole runs per fold
    BOOST_TEST(k.folds[i] == k.folds[i / 4 * 4]);
  t.joint.assign(12, -1);
  BOOST_TEST(test::error_of([&] { data::joint_scheme(t.samples()); }) ==
             "toy.h5: leave-one-joint-out needs every sample's joint and at least two joints");
  const auto one_short = [](int, const std::vector<int>&) { return std::vector<std::uint8_t>{}; };
  BOOST_TEST(test::error_of([&] {
               data::cross_validate(data::run_scheme(t.samples()), t.y, {}, false, one_short);
             }) == "cross_validate: fewer predictions than held-out samples");
}

BOOST_AUTO_TEST_SUITE_END()

// A model's joints are taken from a log by id: the columns reordered, each keeping its id; a
// joint the log lacks is refused, naming both joint sets.
BOOST_AUTO_TEST_CASE(select_joints_matches_columns_by_id) {
  cacc::io::TorqueLog log;
  log.joint_ids = {4, 2, 9}, log.joint_names = {"d", "b", "i"};
  log.time_ms = {0, 1};
  log.tau = {40, 20, 90, 41, 21, 91};
  log.joint_label = {0, 1, 2, 0, 1, 2};
  const cacc::io::TorqueLog s = cacc::data::select_joints(log, {9, 4}, "l.h5", "the model");
  BOOST_TEST(s.joint_ids == (std::vector<int>{9, 4}));
  BOOST_TEST(s.joint_names == (std::vector<std::string>{"i", "d"}));
  BOOST_TEST(s.tau == (std::vector<double>{90, 40, 91, 41}));
  BOOST_TEST(s.joint_label == (std::vector<std::uint8_t>{2, 0, 2, 0}));
  BOOST_TEST(cacc::data::select_joints(log, {}, "l.h5", "the model").tau == log.tau);
  BOOST_TEST(error_of([&] {
               cacc::data::select_joints(log, {4, 7}, "l.h5", "the model M.h5");
             }) == "l.h5: has no joint 7 (its joints: 4 2 9; the model M.h5 reads joints 4 7)");
}

// The loop takes one sample a tick: a gap in time_ms is refused, naming where.
BOOST_AUTO_TEST_CASE(a_gap_in_time_is_refused_for_the_loop) {
  cacc::io::TorqueLog log;
  log.time_ms = {0, 2, 4, 10004, 10006};
  BOOST_TEST(error_of([&] { cacc::data::check_no_gaps(log, 2, "l.h5"); }) ==
             "l.h5: time_ms steps from 4 to 10004 ms at sample 3; the real-time loop takes one "
             "sample every 2 ms (repair the timing: cacc-convert --resample-hz 500)");
  log.time_ms = {0, 2, 4, 6};
  BOOST_CHECK_NO_THROW(cacc::data::check_no_gaps(log, 2, "l.h5"));
}

BOOST_AUTO_TEST_CASE(a_recording_given_twice_is_refused) {
  cacc::io::TorqueLog a;
  a.time_ms = {0, 1, 2};
  a.tau = {0.5, 1.5, -2.0, 3.0, 4.0, 5.0};
  a.joint_ids = {1, 2};
  cacc::io::TorqueLog b = a; // a copy under another name
  cacc::io::TorqueLog c = a;
  c.tau[5] = 5.000000001; // one sample differs
  const std::vector<std::uint64_t> f{cacc::data::recording_fingerprint(a),
                                     cacc::data::recording_fingerprint(c),
                                     cacc::data::recording_fingerprint(b)};
  BOOST_TEST(f[0] != f[1]);
  BOOST_TEST(error_of([&] {
               cacc::data::check_distinct_recordings(f, {"a.h5", "c.h5", "copy.h5"}, "--logs");
             }) == "--logs: copy.h5 holds the same recording as a.h5 (the same samples): a log "
                   "given twice would put its windows in Train and in Test");
  BOOST_CHECK_NO_THROW(cacc::data::check_distinct_recordings({f[0], f[1]}, {"a.h5", "c.h5"}, "x"));
}
