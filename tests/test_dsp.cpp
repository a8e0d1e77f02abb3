// Spectrograms against matplotlib (fixtures from tests/reference/make_dsp_fixtures.py), and the
// direct window -> tensor path against the OpenCV image path and OpenCV's own CLAHE.
#define BOOST_TEST_MODULE dsp
#include "cacc/dsp.hpp"
#include "cacc/image.hpp"
#include "cacc/io/hdf5.hpp"

#include "thesis_data.hpp"

#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <random>

using namespace cacc;
namespace ti = dsp::thesis_image;

namespace {

std::string dsp_fixture(const std::string& f) {
  return std::string(CACC_REFERENCE_DIR) + "/dsp/" + f;
}

std::vector<double> read_doubles(const h5::File& f, const std::string& name) {
  return h5::read_array<double>(f.id(), name, f.path()).data;
}

/// Our rendering of a window, as an RGBA cv::Mat.
cv::Mat render(dsp::ThesisTensor& t, const std::vector<double>& w) {
  std::vector<float> scratch(t.size());
  t.compute(w, scratch.data());
  cv::Mat rgba(ti::height, ti::width, CV_8UC4);
  ti::render_rgba(t.indices().data(), rgba.ptr<std::uint8_t>(0));
  return rgba;
}

std::vector<double> random_window(std::mt19937& g, int kind) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> w(100);
  double walk = 0;
  for (int i = 0; i < 100; ++i) {
    walk += n(g);
    switch (kind % 4) {
    case 0:
      w[i] = n(g);
      break;
    case 1:
      w[i] = walk * 0.05 + 3.0;
      break;
    case 2:
      w[i] = std::sin(0.3 * i * (1 + kind % 7)) + 0.2 * n(g);
      break;
    default:
      w[i] = (i > 50 ? 20.0 : 0.0) + n(g);
      break;
    }
  }
  return w;
}

} // namespace

BOOST_AUTO_TEST_SUITE(psd)

BOOST_AUTO_TEST_CASE(matches_matplotlib_specgram) {
  h5::File f = h5::File::open(dsp_fixture("psd.h5"));
  const int n = int(h5::read_numeric_attrs<std::int64_t>(f.id(), "psds", f.path())[0]);
  dsp::Specgram spec;
  for (int j = 0; j < n; ++j) {
    const auto x = read_doubles(f, "x" + std::to_string(j));
    const auto want = h5::read_array<double>(f.id(), "pxx" + std::to_string(j), f.path());
    BOOST_TEST_REQUIRE(want.dims[0] == 129u);
    BOOST_TEST_REQUIRE(int(want.dims[1]) == spec.segments(x.size()), "length " << x.size());
    std::vector<double> got(want.data.size());
    spec.psd(x, got);
    double worst = 0;
    for (std::size_t i = 0; i < got.size(); ++i)
      worst = std::max(worst, std::abs(got[i] - want.data[i]) / std::abs(want.data[i]));
    BOOST_TEST(worst < 1e-6, "length " << x.size() << ": relative error " << worst);
  }
}

BOOST_AUTO_TEST_CASE(frequencies_and_padding) {
  dsp::Specgram spec;
  BOOST_TEST(spec.bins() == 129);
  BOOST_TEST(spec.frequency(128) == 500.0);
  // A window shorter than NFFT is zero-padded, then windowed: 100 samples of x and of
  // (x followed by zeros) have the same PSD.
  std::vector<double> x(100, 1.0), padded(256, 0.0);
  std::copy(x.begin(), x.end(), padded.begin());
  std::vector<double> a(129), b(129);
  spec.psd(x, a);
  spec.psd(padded, b);
  for (int k = 0; k < 129; ++k) BOOST_TEST(a[k] == b[k]);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(thesis_image)

BOOST_AUTO_TEST_CASE(row_map_edges) {
  BOOST_TEST(ti::row_bin(0) == 128); // 500 Hz at the top
  BOOST_TEST(ti::row_bin(417) == 0); // 0 Hz: rows 417-419
  BOOST_TEST(ti::row_bin(416) == 1);
  BOOST_TEST(ti::row_bin(419) == 0);
}

BOOST_AUTO_TEST_CASE(render_equals_matplotlib) {
  h5::File f = h5::File::open(dsp_fixture("psd.h5"));
  const int n = int(h5::read_numeric_attrs<std::int64_t>(f.id(), "images", f.path())[0]);
  dsp::ThesisTensor t;
  for (int i = 0; i < n; ++i) {
    const cv::Mat want =
        cv::imread(dsp_fixture("spec_" + std::to_string(i) + ".png"), cv::IMREAD_UNCHANGED);
    BOOST_TEST_REQUIRE(want.cols == ti::width);
    BOOST_TEST_REQUIRE(want.rows == ti::height);
    BOOST_TEST_REQUIRE(want.channels() == 4);
    cv::Mat got_bgra;
    cv::cvtColor(render(t, read_doubles(f, "w" + std::to_string(i))), got_bgra,
                 cv::COLOR_RGBA2BGRA);
    cv::Mat diff;
    cv::absdiff(got_bgra, want, diff);
    const std::size_t values = diff.total() * 4;
    std::size_t off = 0;
    double worst = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    for (std::size_t k = 0; k < values; ++k) off += diff.ptr<std::uint8_t>(0)[k] > 1;
    BOOST_TEST(double(off) / double(values) <= 0.001,
               "window " << i << ": " << off << " values off by more than 1, worst " << worst);
  }
}

BOOST_AUTO_TEST_CASE(thesis_images_have_this_geometry, *test::needs_thesis_data()) {
  // The real thesis images (matplotlib 3.5.1): 573x420, all columns equal, every colour a
  // viridis entry, and rows that show the same bin have the same colour.
  namespace fs = std::filesystem;
  int checked = 0;
  for (const char* cls : {"0", "1", "2"}) {
    int taken = 0;
    for (const auto& e : fs::directory_iterator(std::string(CACC_THESIS_DATA) + "/Train/" + cls)) {
      if (taken++ == 15) break;
      const cv::Mat im = image::load_rgb(e.path().string());
      BOOST_TEST_REQUIRE(im.cols == ti::width);
      BOOST_TEST_REQUIRE(im.rows == ti::height);
      bool columns_equal = true, in_lut = true, rows_consistent = true;
      std::array<int, 129> bin_colour;
      bin_colour.fill(-1);
      for (int r = 0; r < im.rows; ++r) {
        const auto* row = im.ptr<std::uint8_t>(r);
        for (int x = 1; x < im.cols && columns_equal; ++x)
          columns_equal = std::equal(row, row + 3, row + 3 * x);
        const int lut_index =
            int(std::find_if(dsp::viridis_lut.begin(), dsp::viridis_lut.end(),
                             [&](const auto& c) { return std::equal(c.begin(), c.end(), row); }) -
                dsp::viridis_lut.begin());
        in_lut = in_lut && lut_index < 256;
        int& seen = bin_colour[std::size_t(ti::row_bin(r))];
        const int code = row[0] << 16 | row[1] << 8 | row[2];
        rows_consistent = rows_consistent && (seen < 0 || seen == code);
        seen = code;
      }
      BOOST_TEST(columns_equal, e.path());
      BOOST_TEST(in_lut, e.path());
      BOOST_TEST(rows_consistent, e.path());
      ++checked;
    }
  }
  BOOST_TEST(checked == 45);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(tensor_path)

BOOST_AUTO_TEST_CASE(area_weights_sum_to_one) {
  for (auto [s, d] : {std::pair{420, 32}, {573, 32}, {420, 28}, {64, 32}, {33, 7}})
    for (const auto& row : dsp::opencv::area_weights(s, d)) {
      double sum = 0;
      for (auto [i, w] : row) sum += w;
      BOOST_TEST(std::abs(sum - 1.0) < 1e-9);
    }
}

BOOST_AUTO_TEST_CASE(clahe_equals_opencv) {
  std::mt19937 g(5);
  for (auto [h, w, tiles, clip] : {std::tuple{32, 32, 8, 40.0},
                                   {32, 32, 8, 2.0},
                                   {32, 32, 4, 25.6},
                                   {32, 32, 5, 3.0},
                                   {28, 20, 8, 40.0},
                                   {32, 32, 8, 0.0}}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<std::uint8_t> col(static_cast<std::size_t>(h));
      std::uniform_int_distribution<int> u(0, 255), lo(0, 40);
      const int base = u(g) % 200;
      for (auto& v : col) v = std::uint8_t(trial % 2 ? base + lo(g) : u(g));
      cv::Mat img(h, w, CV_8UC1);
      for (int y = 0; y < h; ++y) img.row(y).setTo(col[std::size_t(y)]);
      cv::Mat want;
      cv::createCLAHE(clip, cv::Size(tiles, tiles))->apply(img, want);
      std::vector<std::uint8_t> lut(std::size_t(tiles) * 256), got(std::size_t(h) * w);
      dsp::opencv::clahe_constant_columns(col.data(), h, w, tiles, tiles, clip, lut.data(),
                                          got.data());
      BOOST_TEST(std::equal(got.begin(), got.end(), want.ptr<std::uint8_t>(0)),
                 h << "x" << w << " tiles " << tiles << " clip " << clip << " trial " << trial);
    }
  }
}

BOOST_AUTO_TEST_CASE(direct_path_equals_image_path) {
  std::mt19937 g(11);
  for (auto p : {dsp::PreprocessParams{}, dsp::PreprocessParams{32, true, 25.6, 8},
                 dsp::PreprocessParams{32, false, 40, 8}, dsp::PreprocessParams{28, true, 4, 4},
                 dsp::PreprocessParams{32, true, 2, 5}}) {
    dsp::ThesisTensor t(p);
    std::vector<float> direct(t.size()), via_image(t.size());
    int mismatched = 0;
    for (int trial = 0; trial < 60; ++trial) {
      const auto w = random_window(g, trial);
      t.compute(w, direct.data());
      cv::Mat rgba(ti::height, ti::width, CV_8UC4), rgb;
      ti::render_rgba(t.indices().data(), rgba.ptr<std::uint8_t>(0));
      cv::cvtColor(rgba, rgb, cv::COLOR_RGBA2RGB);
      image::preprocess(rgb, p, via_image);
      mismatched += direct != via_image;
    }
    BOOST_TEST(mismatched == 0,
               "size " << p.size << " clip " << p.clip_limit << " tiles " << p.tiles);
  }
}

BOOST_AUTO_TEST_CASE(amplitude_is_lost_in_the_thesis_image) {
  std::mt19937 g(3);
  const auto w = random_window(g, 0);
  auto w75 = w;
  for (auto& v : w75) v *= 7.5;
  dsp::ThesisTensor t;
  std::vector<float> a(t.size()), b(t.size());
  t.compute(w, a.data());
  t.compute(w75, b.data());
  BOOST_TEST(a == b);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(representations)

BOOST_AUTO_TEST_CASE(thesis_representation_is_the_thesis_tensor) {
  std::mt19937 g(9);
  const auto w = random_window(g, 1);
  dsp::WindowTensor<dsp::repr::Thesis> r;
  dsp::ThesisTensor t;
  std::vector<float> a(r.elems), b(t.size());
  r.compute(w, a.data());
  t.compute(w, b.data());
  BOOST_TEST(a == b);
}

BOOST_AUTO_TEST_CASE(fixed_db_keeps_amplitude) {
  std::mt19937 g(3);
  const auto w = random_window(g, 0);
  auto w75 = w;
  for (auto& v : w75) v *= 7.5;
  dsp::WindowTensor<dsp::repr::FixedDb> r;
  std::vector<float> a(r.elems), b(r.elems);
  r.compute(w, a.data());
  r.compute(w75, b.data());
  BOOST_TEST(a != b); // the thesis image cannot tell these apart (amplitude_is_lost...)
  // 7.5 x is +17.5 dB: on the fixed 100 dB scale the bright end moves up.
  BOOST_TEST(*std::max_element(b.begin(), b.end()) >= *std::max_element(a.begin(), a.end()));
}

BOOST_AUTO_TEST_CASE(time_frequency_sees_when_energy_arrives) {
  // An impulse early and one late in the window give the same thesis-style PSD shape but a
  // different time-frequency image: energy in the left or the right frames.
  std::vector<double> early(100, 0.0), late(100, 0.0);
  early[10] = 5.0, late[90] = 5.0;
  for (int i = 0; i < 100; ++i)
    early[std::size_t(i)] += 0.01 * std::sin(i), late[std::size_t(i)] += 0.01 * std::sin(i);
  dsp::WindowTensor<dsp::repr::TimeFrequency> r;
  std::vector<float> a(r.elems), b(r.elems);
  r.compute(early, a.data());
  r.compute(late, b.data());
  auto brightness = [](const std::vector<float>& v, int x0, int x1) {
    double s = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = x0; x < x1; ++x)
        s += v[(std::size_t(y) * 32 + x) * 3 + 1]; // viridis green rises
    return s;
  };
  BOOST_TEST(brightness(a, 0, 12) > brightness(a, 20, 32));
  BOOST_TEST(brightness(b, 20, 32) > brightness(b, 0, 12));
}

BOOST_AUTO_TEST_CASE(multi_joint_channels_follow_their_joint) {
  std::mt19937 g(4);
  auto j0 = random_window(g, 0), j1 = random_window(g, 2);
  std::vector<double> both(j0);
  both.insert(both.end(), j1.begin(), j1.end());
  dsp::WindowTensor<dsp::repr::MultiJoint<2>> two;
  dsp::WindowTensor<dsp::repr::MultiJoint<1>> one;
  std::vector<float> t2(two.elems), t1(one.elems);
  two.compute(both, t2.data());
  one.compute(j1, t1.data());
  for (std::size_t i = 0; i < t1.size(); ++i) BOOST_TEST_REQUIRE(t2[i * 2 + 1] == t1[i]);
}

BOOST_AUTO_TEST_SUITE_END()
