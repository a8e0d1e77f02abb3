// Spectrograms against matplotlib (fixtures from tests/reference/make_dsp_fixtures.py), and the
// direct window -> tensor path against the OpenCV image path and OpenCV's own CLAHE.
#define BOOST_TEST_MODULE dsp
#include "cacc/dsp.hpp"
#include "cacc/image.hpp"
#include "cacc/io/hdf5.hpp"

#include "common/files.hpp"
#include "error_of.hpp"
#include "thesis_data.hpp"

#include <boost/test/unit_test.hpp>

#include <complex>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <random>
#include <tuple>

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

// Every FFT backend this build has (dsp/fft.hpp): FFTW and KissFFT give matplotlib's PSDs alike.
using FftBackends = std::tuple<
#ifdef CACC_HAVE_FFTW
    dsp::FftwRealFft
#endif
#if defined(CACC_HAVE_FFTW) && defined(CACC_HAVE_KISSFFT)
    ,
#endif
#ifdef CACC_HAVE_KISSFFT
    dsp::KissRealFft
#endif
    >;

BOOST_AUTO_TEST_CASE_TEMPLATE(matches_matplotlib_specgram, Fft, FftBackends) {
  h5::File f = h5::File::open(dsp_fixture("psd.h5"));
  const int n = int(h5::read_numeric_attrs<std::int64_t>(f.id(), "psds", f.path())[0]);
  dsp::BasicSpecgram<Fft> spec;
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

#if defined(CACC_HAVE_FFTW) && defined(CACC_HAVE_KISSFFT)
BOOST_AUTO_TEST_CASE(kissfft_equals_fftw_and_a_direct_dft) {
  std::mt19937 g(7);
  std::normal_distribution<double> d(0.0, 3.0);
  for (const int n : {2, 8, 256, 250, 14}) { // 250 and 14: KissFFT's radix-5 and generic (7) paths
    dsp::FftwRealFft a(n);
    dsp::KissRealFft b(n);
    std::vector<double> x(static_cast<std::size_t>(n));
    for (auto& v : x) v = d(g);
    std::copy(x.begin(), x.end(), a.input());
    std::copy(x.begin(), x.end(), b.input());
    a.execute(), b.execute();
    double scale = 0;
    for (double v : x) scale += std::abs(v);
    for (int k = 0; k <= n / 2; ++k) {
      std::complex<double> direct = 0;
      for (int i = 0; i < n; ++i)
        direct += x[std::size_t(i)] * std::polar(1.0, -2.0 * std::numbers::pi * k * i / n);
      BOOST_TEST(std::abs(b.output(k) - a.output(k)) <= 1e-12 * scale, "n " << n << " bin " << k);
      BOOST_TEST(std::abs(b.output(k) - direct) <= 1e-11 * scale, "n " << n << " bin " << k);
    }
  }
  BOOST_TEST(test::error_of([] { dsp::KissRealFft(255); }) ==
             "KissFFT's real FFT needs an even size of at least 2, not 255");
}
#endif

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

BOOST_AUTO_TEST_SUITE(profile)

namespace {
/// The profile recovered from an RGB(A) image in memory.
std::vector<float> profile_of_image(const cv::Mat& im, dsp::ProfileParams p) {
  cv::Mat rgb;
  cv::cvtColor(im, rgb, im.channels() == 4 ? cv::COLOR_BGRA2RGB : cv::COLOR_BGR2RGB);
  const auto idx = dsp::thesis_image_indices(rgb.ptr<std::uint8_t>(), rgb.cols, rgb.rows, "image");
  std::vector<float> out(std::size_t(dsp::profile_bins) * p.channels());
  dsp::profile_from_indices(idx.data(), nullptr, p, out.data());
  return out;
}
} // namespace

// A window's profile computed from its samples equals the one recovered from matplotlib's drawing
// of it, value for value: models trained on either run on either.
BOOST_AUTO_TEST_CASE(profile_of_samples_equals_profile_of_matplotlib_image) {
  h5::File f = h5::File::open(dsp_fixture("psd.h5"));
  const int n = int(h5::read_numeric_attrs<std::int64_t>(f.id(), "images", f.path())[0]);
  dsp::ProfileTensor t;
  BOOST_TEST(t.channels() == 2);
  std::vector<float> got(t.size());
  for (int i = 0; i < n; ++i) {
    t.compute(read_doubles(f, "w" + std::to_string(i)), got.data());
    const auto want = profile_of_image(
        cv::imread(dsp_fixture("spec_" + std::to_string(i) + ".png"), cv::IMREAD_UNCHANGED), {});
    BOOST_TEST(got == want, "window " << i);
  }
  BOOST_TEST(n >= 8);
}

// The profile holds the dB values min-max scaled to colour indices (by hand: the loudest bin is
// 255 / 255, the quietest 0), then each bin's position.
BOOST_AUTO_TEST_CASE(channels_by_hand) {
  std::vector<double> w(100);
  for (int i = 0; i < 100; ++i) w[std::size_t(i)] = std::sin(2 * 3.141592653589793 * 125 * i / 1e3);
  dsp::ProfileTensor t({true, true});
  BOOST_TEST(t.channels() == 3);
  std::vector<float> p(t.size());
  t.compute(w, p.data());
  int peak = 0;
  for (int k = 0; k < dsp::profile_bins; ++k)
    if (p[std::size_t(k) * 3] > p[std::size_t(peak) * 3]) peak = k;
  BOOST_TEST(peak == 32); // 125 Hz at 1000 / 256 Hz a bin
  BOOST_TEST(p[std::size_t(peak) * 3] == 1.0f);
  BOOST_TEST(*std::min_element(p.begin(), p.end()) == 0.0f);
  BOOST_TEST(p[std::size_t(64) * 3 + 2] == 0.5f); // position of bin 64 of 0..128
  // Absolute level: 7.5 x the signal is 17.5 dB louder, /100 on the fixed scale; the image
  // channel does not change.
  auto loud = w;
  for (auto& v : loud) v *= 7.5;
  std::vector<float> q(t.size());
  t.compute(loud, q.data());
  BOOST_TEST(q[std::size_t(peak) * 3] == p[std::size_t(peak) * 3]);
  BOOST_TEST(std::abs((q[std::size_t(peak) * 3 + 1] - p[std::size_t(peak) * 3 + 1]) -
                      20 * std::log10(7.5) / 100) < 1e-6);
}

// The whole-arm profile: each joint's absolute level side by side, then the bin position; joint
// 3's channel against matplotlib's PSD of its window in dB on the fixed scale, every joint's
// against the one-joint profile of its window alone.
BOOST_AUTO_TEST_CASE(arm_profile_holds_each_joints_level) {
  h5::File f = h5::File::open(dsp_fixture("psd.h5"));
  std::vector<double> arm;
  for (int j = 0; j < 7; ++j) {
    const auto w = read_doubles(f, j == 3 ? std::string("x0") : "w" + std::to_string(j));
    BOOST_TEST_REQUIRE(w.size() == 100u);
    arm.insert(arm.end(), w.begin(), w.end());
  }
  const auto p = dsp::repr::ProfileArm<7>::params;
  dsp::ProfileTensor t(p), one({true, false});
  BOOST_TEST(t.channels() == 8);
  std::vector<float> got(t.size()), single(one.size());
  t.compute(arm, got.data());
  const auto pxx = h5::read_array<double>(f.id(), "pxx0", f.path());
  for (int k = 0; k < dsp::profile_bins; ++k) {
    const double want =
        std::clamp((10 * std::log10(pxx.data[std::size_t(k)]) + 70) / 100, 0.0, 1.0);
    BOOST_TEST(std::abs(got[std::size_t(k) * 8 + 3] - want) < 1e-6, "bin " << k);
    BOOST_TEST(got[std::size_t(k) * 8 + 7] == float(k) / 128.0f);
  }
  for (std::size_t j = 0; j < 7; ++j) {
    one.compute(std::span<const double>(arm).subspan(j * 100, 100), single.data());
    for (std::size_t k = 0; k < std::size_t(dsp::profile_bins); ++k)
      BOOST_TEST_REQUIRE(got[k * 8 + j] == single[k * 2 + 1], "joint " << j << " bin " << k);
  }
  BOOST_CHECK_THROW(dsp::make_window_tensor("profile_arm", {}, 1), Error);
  BOOST_TEST(dsp::make_window_tensor("profile_arm", {}, 7)->shape().str() == "1x129x8");
}

// The detrended whole-arm profile: each joint's absolute level, then its level with the window's
// mean removed (against matplotlib's PSD of the window less its mean, on the fixed scale), then
// the bin position. A steady load (window 1 carries an offset of 12) leaves the detrended level
// alone.
BOOST_AUTO_TEST_CASE(detrended_arm_profile_holds_each_joints_change) {
  h5::File f = h5::File::open(dsp_fixture("psd.h5"));
  std::vector<double> arm;
  for (int j = 0; j < 7; ++j) {
    const auto w = read_doubles(f, "w" + std::to_string(j));
    arm.insert(arm.end(), w.begin(), w.end());
  }
  const auto p = dsp::repr::ProfileArmDetrend<7>::params;
  dsp::ProfileTensor t(p), plain(dsp::repr::ProfileArm<7>::params);
  BOOST_TEST(t.channels() == 15);
  BOOST_TEST(dsp::repr::ProfileArmDetrend<7>::channels == 15);
  std::vector<float> got(t.size()), abs(plain.size());
  t.compute(arm, got.data());
  plain.compute(arm, abs.data());
  for (int j = 0; j < 7; ++j) {
    const auto pxx =
        h5::read_array<double>(f.id(), "pxx_w" + std::to_string(j) + "_mean", f.path());
    for (std::size_t k = 0; k < std::size_t(dsp::profile_bins); ++k) {
      const double want = std::clamp((10 * std::log10(pxx.data[k]) + 70) / 100, 0.0, 1.0);
      BOOST_TEST_REQUIRE(std::abs(got[k * 15 + std::size_t(2 * j) + 1] - want) < 1e-6,
                         "joint " << j << " bin " << k);
      BOOST_TEST_REQUIRE(got[k * 15 + std::size_t(2 * j)] == abs[k * 8 + std::size_t(j)]);
    }
  }
  for (std::size_t k = 0; k < std::size_t(dsp::profile_bins); ++k)
    BOOST_TEST(got[k * 15 + 14] == float(k) / 128.0f);
  // Window 1's offset of 12 dominates its absolute level at low frequencies, not its detrended one.
  BOOST_TEST(got[2] > got[3] + 0.2f);
  auto shifted = arm;
  for (std::size_t i = 100; i < 200; ++i) shifted[i] += 30.0;
  std::vector<float> again(t.size());
  t.compute(shifted, again.data());
  for (std::size_t k = 0; k < std::size_t(dsp::profile_bins); ++k)
    BOOST_TEST_REQUIRE(std::abs(again[k * 15 + 3] - got[k * 15 + 3]) < 1e-4, "bin " << k);
  BOOST_TEST(dsp::make_window_tensor("profile_arm_detrend", {}, 7)->shape().str() == "1x129x15");
  BOOST_TEST(dsp::profile_params_for_channels("profile_arm_detrend", 15)->joints == 7);
  BOOST_TEST(dsp::profile_params_for_channels("profile_arm", 8)->joints == 7);
  BOOST_TEST(!dsp::profile_params_for_channels("profile_arm_detrend", 8));
  BOOST_TEST(dsp::whole_arm_representation("profile_arm_detrend"));
  BOOST_TEST(!dsp::whole_arm_representation("profile_abs"));
}

BOOST_AUTO_TEST_CASE(images_that_are_no_spectrogram_are_refused) {
  cv::Mat small(100, 100, CV_8UC3, cv::Scalar(84, 1, 68));
  BOOST_CHECK_EXCEPTION(profile_of_image(small, {}), Error, [](const Error& e) {
    return std::string(e.what()).find("573x420, this image is 100x100") != std::string::npos;
  });
  cv::Mat grey(ti::height, ti::width, CV_8UC3, cv::Scalar(128, 128, 128));
  BOOST_CHECK_EXCEPTION(profile_of_image(grey, {}), Error, [](const Error& e) {
    return std::string(e.what()).find("no viridis colour") != std::string::npos;
  });
  std::vector<float> out(129 * 3);
  BOOST_CHECK_EXCEPTION(
      image::image_profile(grey, {true, true}, out.data(), "x.png"), Error, [](const Error& e) {
        return std::string(e.what()).find("no absolute level") != std::string::npos;
      });
}

// On the thesis's own images: the recovered indices, drawn again, give back the image bit for bit
// (viridis' two duplicate entries are one colour, so either index draws it).
BOOST_AUTO_TEST_CASE(thesis_images_round_trip, *test::needs_thesis_data()) {
  namespace fs = std::filesystem;
  int checked = 0;
  cv::Mat back(ti::height, ti::width, CV_8UC4);
  for (const char* cls : {"0", "1", "2"}) {
    int taken = 0;
    for (const auto& e : fs::directory_iterator(std::string(CACC_THESIS_DATA) + "/Train/" + cls)) {
      if (taken++ == 20) break;
      const cv::Mat rgb = image::load_rgb(e.path().string());
      const auto idx =
          dsp::thesis_image_indices(rgb.ptr<std::uint8_t>(), rgb.cols, rgb.rows, e.path());
      ti::render_rgba(idx.data(), back.ptr<std::uint8_t>());
      cv::Mat back_rgb;
      cv::cvtColor(back, back_rgb, cv::COLOR_RGBA2RGB);
      BOOST_TEST(cv::norm(back_rgb, rgb, cv::NORM_INF) == 0.0, e.path());
      ++checked;
    }
  }
  BOOST_TEST(checked == 60);
}

BOOST_AUTO_TEST_CASE(augmentation_moves_peaks_within_its_limits) {
  const dsp::ProfileParams p{false, true};
  std::vector<float> one(std::size_t(dsp::profile_bins) * 2, 0.0f);
  for (int k = 0; k < dsp::profile_bins; ++k) one[std::size_t(k) * 2 + 1] = float(k) / 128;
  one[std::size_t(80) * 2] = 1.0f; // a peak at bin 80
  const int n = 400;
  std::vector<float> x;
  for (int i = 0; i < n; ++i) x.insert(x.end(), one.begin(), one.end());
  Rng r(3);
  auto peaks = [&](dsp::ProfileAugment a) {
    auto y = x;
    dsp::augment_profiles(y.data(), n, p, a, r);
    std::vector<double> at;
    for (int s = 0; s < n; ++s) {
      const float* v = y.data() + std::size_t(s) * dsp::profile_bins * 2;
      double num = 0, den = 0;
      for (int k = 0; k < dsp::profile_bins; ++k) {
        num += k * v[k * 2], den += v[k * 2];
        BOOST_TEST_REQUIRE(v[k * 2 + 1] == one[std::size_t(k) * 2 + 1]); // position untouched
        BOOST_TEST_REQUIRE((v[k * 2] >= 0.0f && v[k * 2] <= 1.0f));
      }
      at.push_back(num / den);
    }
    return std::pair{*std::min_element(at.begin(), at.end()),
                     *std::max_element(at.begin(), at.end())};
  };
  const auto none = peaks({0, 0, 0});
  BOOST_TEST(none.first == 80.0);
  BOOST_TEST(none.second == 80.0);
  const auto shift = peaks({0, 1.5, 0});
  BOOST_TEST(shift.first >= 78.5 - 1e-4);
  BOOST_TEST(shift.second <= 81.5 + 1e-4);
  BOOST_TEST(shift.second - shift.first > 2.5); // 400 draws span most of the 3 bins
  const auto stretch = peaks({0.1, 0, 0});
  BOOST_TEST(stretch.first >= 72.0 - 1e-4); // 80 x 0.9
  BOOST_TEST(stretch.second <= 88.0 + 1e-4);
  BOOST_TEST(stretch.second - stretch.first > 14.0);
}

BOOST_AUTO_TEST_SUITE_END()

// PNG reading: the fast path (image/png_fast.hpp) against pixels written by an independent
// encoder (tests/reference/make_png_fixtures.py, every row filter) and against libpng's path, on
// the fixtures and the thesis's images; what it does not take goes to libpng.
BOOST_AUTO_TEST_SUITE(png_reading)

namespace {
std::vector<unsigned char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}
} // namespace

BOOST_AUTO_TEST_CASE(every_row_filter_gives_the_encoder_s_pixels) {
  for (const auto& [name, w, h] :
       {std::tuple{"png_rgb_filters", 37, 23}, std::tuple{"png_rgba_filters", 41, 19},
        std::tuple{"png_rgba_gamma", 41, 19}}) {
    const std::string png = test::fixture(std::string(name) + ".png");
    auto raw = bytes_of(test::fixture(std::string(name) + ".rgb"));
    BOOST_TEST_REQUIRE(raw.size() == std::size_t(w) * h * 3);
    const cv::Mat want(h, w, CV_8UC3, raw.data());
    const cv::Mat got = image::load_rgb(png);
    BOOST_TEST(same(got, want), name);
    BOOST_TEST(same(image::detail::load_png_rgb(png, bytes_of(png)), want), name);
    cv::Mat fast;
    const bool taken = image::detail::decode_png_fast(png, bytes_of(png), fast);
    BOOST_TEST(taken == (std::string(name) != "png_rgba_gamma"), name); // gAMA: libpng's
  }
}

BOOST_AUTO_TEST_CASE(a_damaged_file_is_refused_naming_it) {
  const std::string png = test::fixture("png_rgb_filters.png");
  const auto good = bytes_of(png);
  auto refuse = [&](std::vector<unsigned char> b) {
    cv::Mat m;
    return test::error_of([&] { image::detail::decode_png_fast("x.png", b, m); });
  };
  auto b = good;
  b[good.size() - 30] ^= 0x40; // inside the last IDAT: its CRC no longer matches
  BOOST_TEST(refuse(b) == "x.png: not a readable image (chunk CRC mismatch)");
  b = good;
  b.resize(good.size() - 20);
  BOOST_TEST(refuse(b) == "x.png: not a readable image (truncated chunk)");
  // A broken deflate stream under a correct CRC: the first IDAT's bytes, CRC recomputed.
  b = good;
  std::size_t at = 8;
  while (std::string(reinterpret_cast<const char*>(&b[at + 4]), 4) != "IDAT")
    at += 12 + image::detail::be32(&b[at]);
  const std::uint32_t len = image::detail::be32(&b[at]);
  for (std::size_t i = 2; i < len; i += 3) b[at + 8 + i] ^= 0x5a;
  const std::uint32_t crc = std::uint32_t(libdeflate_crc32(0, &b[at + 4], len + 4));
  for (int k = 0; k < 4; ++k) b[at + 8 + len + std::size_t(k)] = std::uint8_t(crc >> (24 - 8 * k));
  BOOST_TEST(refuse(b) == "x.png: not a readable image (corrupt image data)");
}

BOOST_AUTO_TEST_CASE(thesis_images_read_as_libpng_reads_them, *test::needs_thesis_data()) {
  namespace fs = std::filesystem;
  int checked = 0, fast = 0;
  for (const auto& e : fs::recursive_directory_iterator(std::string(CACC_THESIS_DATA) + "/Train")) {
    if (e.path().extension() != ".png" || checked++ % 10) continue;
    const auto b = bytes_of(e.path().string());
    cv::Mat m;
    fast += image::detail::decode_png_fast(e.path().string(), b, m);
    BOOST_TEST(same(m, image::detail::load_png_rgb(e.path().string(), b)), e.path());
  }
  BOOST_TEST(fast == (checked + 9) / 10);
  BOOST_TEST(checked > 3000);
}

BOOST_AUTO_TEST_SUITE_END()

// The own-length taper (Preprocess taper=window): a Hann over the window's own samples, then
// zero-padded, against the periodogram written out by hand (a direct DFT: scipy.signal.periodogram
// with window 'hann' (symmetric), nfft 256, scaling 'density', one-sided).
BOOST_AUTO_TEST_SUITE(own_taper)

BOOST_AUTO_TEST_CASE(a_short_window_is_tapered_over_its_own_samples) {
  const std::size_t n = 10;
  const double fs = 100;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = 0.7 + std::sin(0.9 * double(i)) + 0.1 * double(i);
  dsp::Specgram s(dsp::SpecgramParams{256, 128, fs});
  std::vector<double> got(129);
  s.segment_psd_own_taper(x.data(), n, got.data());
  double wsum = 0;
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i)
    w[i] = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * double(i) / double(n - 1)),
    wsum += w[i] * w[i];
  for (int k = 0; k < 129; ++k) {
    std::complex<double> X = 0;
    for (std::size_t i = 0; i < n; ++i)
      X += x[i] * w[i] * std::polar(1.0, -2 * std::numbers::pi * double(k) * double(i) / 256.0);
    const double want = std::norm(X) / (fs * wsum) * (k == 0 || k == 128 ? 1.0 : 2.0);
    BOOST_TEST(got[std::size_t(k)] == want, boost::test_tools::tolerance(1e-9));
  }
  // matplotlib's rule weights the same 10 samples by hanning(256)[0:10] (at most 0.0013): the
  // profile's absolute level of a 100 Hz window nearly vanishes; the own taper keeps it.
  dsp::ProfileParams p{true, true, false, 1, false};
  dsp::ProfileTensor nfft(p, dsp::SpecgramParams{256, 128, fs}, dsp::Taper::nfft),
      own(p, dsp::SpecgramParams{256, 128, fs}, dsp::Taper::window);
  std::vector<float> a(nfft.size()), b(own.size());
  nfft.compute(x, a.data()), own.compute(x, b.data());
  BOOST_TEST(b[0] > a[0] + 0.2, "absolute level at 0 Hz: nfft " << a[0] << ", own " << b[0]);
  // A window as long as NFFT tapered either way is the same window.
  std::vector<double> y(256);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = std::cos(0.3 * double(i));
  std::vector<double> p1(129), p2(129);
  s.segment_psd(y.data(), 256, p1.data());
  s.segment_psd_own_taper(y.data(), 256, p2.data());
  for (int k = 0; k < 129; ++k)
    BOOST_TEST(p1[std::size_t(k)] == p2[std::size_t(k)], boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(the_taper_travels_with_the_preprocessing) {
  dsp::PreprocessParams p;
  BOOST_TEST(dsp::to_string(p) == "size=32;clahe=1;clip_limit=40;tiles=8"); // as before
  p.taper = dsp::Taper::window;
  BOOST_TEST(dsp::to_string(p) == "size=32;clahe=1;clip_limit=40;tiles=8;taper=window");
  BOOST_TEST((dsp::parse_preprocess(dsp::to_string(p)) == p));
  BOOST_TEST(test::error_of([] { dsp::parse_preprocess("taper=hamming", "m.h5"); }) ==
             "m.h5: preprocess 'taper=hamming': taper 'hamming' is neither nfft nor window");
}

BOOST_AUTO_TEST_SUITE_END()
