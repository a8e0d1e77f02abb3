// The model file: round trip, and every way a file can be wrong failing with a clear message.
#define BOOST_TEST_MODULE model_file
#include "cacc/realtime/recipe.hpp"
#include "common.hpp"

#include <filesystem>
#include <fstream>

using namespace cacc;
namespace fs = std::filesystem;
using Net = models::ThesisNet;

namespace {

using test::TempDir;

/// The error message of load_model, or "" when it loads.
std::string load_error(const std::string& path, const Topology& t = Net::topology()) {
  try {
    io::load_model(path, t);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// Copies the thesis fixture and lets `edit` change one thing with the HDF5 API.
template <class F>
std::string edited(const TempDir& d, F&& edit) {
  const std::string p = d / "edited.h5";
  fs::copy_file(test::fixture("thesis_net.model.h5"), p, fs::copy_options::overwrite_existing);
  hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  BOOST_REQUIRE(f >= 0);
  edit(f);
  H5Fclose(f);
  return p;
}

} // namespace

BOOST_AUTO_TEST_SUITE(model_file)

BOOST_AUTO_TEST_CASE(round_trip_is_exact) {
  TempDir d;
  const auto m = io::load_model(test::fixture("thesis_net.model.h5"), Net::topology());
  BOOST_TEST(m.info.classes == (std::vector<std::string>{"No Contact", "Contact", "Collision"}));
  io::save_model(d / "m.h5", Net::topology(), m.weights, m.info.classes, {{"trained_by", "test"}});
  const auto back = io::load_model(d / "m.h5", Net::topology());
  BOOST_TEST(back.info.metadata.at("trained_by") == "test");
  BOOST_TEST(back.info.metadata.at("cacc_version") == cacc::version); // who wrote it
  for (std::size_t i = 0; i < m.weights.layers.size(); ++i) {
    BOOST_TEST(back.weights.layers[i].arrays == m.weights.layers[i].arrays);
    BOOST_TEST(back.weights.layers[i].epsilon == m.weights.layers[i].epsilon);
  }
  BOOST_TEST(!fs::exists(d / ("m.h5.tmp-" + std::to_string(::getpid()))));
}

// An ensemble: its members in /layers and /members/NN/layers, every one read back exactly.
BOOST_AUTO_TEST_CASE(an_ensemble_round_trips_member_by_member) {
  TempDir d;
  const auto t = Net::topology();
  const std::vector<Weights> w{Weights::random(t, 1), Weights::random(t, 2), Weights::random(t, 3)};
  const std::vector<std::string> classes{"No Contact", "Contact", "Collision"};
  io::save_model(d / "e.h5", t, std::span<const Weights>(w), classes);
  BOOST_TEST(io::read_model_info(d / "e.h5").ensemble == 3);
  const auto back = io::load_model(d / "e.h5", t);
  BOOST_TEST(back.members() == 3);
  const auto all = back.all();
  for (std::size_t m = 0; m < w.size(); ++m)
    for (std::size_t i = 0; i < t.layers.size(); ++i)
      BOOST_TEST(all[m].layers[i].arrays == w[m].layers[i].arrays);
  BOOST_TEST(all[1].layers[0].arrays != all[0].layers[0].arrays); // three different networks
  // saved again as it was loaded: the same members
  io::save_model(d / "f.h5", t, back, {});
  BOOST_TEST(io::load_model(d / "f.h5", t).others.at(1).layers[0].arrays == w[2].layers[0].arrays);
  // one network: no ensemble attribute, one member
  io::save_model(d / "one.h5", t, w[0], classes);
  BOOST_TEST(io::load_model(d / "one.h5", t).members() == 1);
  BOOST_TEST(io::read_model_info(d / "one.h5").ensemble == 1);
}

BOOST_AUTO_TEST_CASE(a_broken_ensemble_is_refused_naming_the_member) {
  TempDir d;
  const auto t = Net::topology();
  const std::vector<Weights> w{Weights::random(t, 1), Weights::random(t, 2)};
  const std::string p = d / "e.h5";
  io::save_model(p, t, std::span<const Weights>(w), {"No Contact", "Contact", "Collision"});
  auto copy = [&](const std::string& name, auto&& edit) {
    const std::string q = d / name;
    fs::copy_file(p, q, fs::copy_options::overwrite_existing);
    hid_t f = H5Fopen(q.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    BOOST_REQUIRE(f >= 0);
    edit(f);
    H5Fclose(f);
    return q;
  };
  const auto missing =
      copy("missing.h5", [](hid_t f) { H5Ldelete(f, "members/01/layers/02_conv2d", H5P_DEFAULT); });
  BOOST_TEST(contains(load_error(missing), "members/01/layers"), load_error(missing));
  BOOST_TEST(contains(load_error(missing), "missing group 02_conv2d"), load_error(missing));
  auto set_count = [](std::int64_t k) {
    return [k](hid_t f) {
      hid_t a = H5Aopen(f, "ensemble", H5P_DEFAULT);
      H5Awrite(a, H5T_NATIVE_INT64, &k);
      H5Aclose(a);
    };
  };
  const auto three = copy("three.h5", set_count(3)); // says 3, holds 2
  BOOST_TEST(contains(load_error(three), "members/02/layers"), load_error(three));
  for (const std::int64_t k : {0, -1, 65}) {
    const auto bad = copy("bad.h5", set_count(k));
    BOOST_TEST(contains(load_error(bad), "ensemble must be one integer in 1..64"), load_error(bad));
    BOOST_TEST(load_error(bad).rfind(bad + ": ", 0) == 0u); // it names the file
  }
  const auto nan = copy("nan.h5", [](hid_t f) {
    hid_t ds = H5Dopen2(f, "members/01/layers/00_conv2d/bias", H5P_DEFAULT);
    std::vector<float> v(32, std::nanf(""));
    H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
  });
  BOOST_TEST(contains(load_error(nan), "members/01"), load_error(nan));
  BOOST_TEST(contains(load_error(nan), "non-finite"), load_error(nan));
}

BOOST_AUTO_TEST_CASE(missing_file) {
  BOOST_TEST(contains(load_error("/nonexistent/m.h5"), "no such file"));
}

BOOST_AUTO_TEST_CASE(not_hdf5) {
  TempDir d;
  std::ofstream(d / "junk.h5") << "this is not an HDF5 file\n";
  BOOST_TEST(contains(load_error(d / "junk.h5"), "not a readable HDF5 file"));
}

BOOST_AUTO_TEST_CASE(truncated_file) {
  TempDir d;
  const auto src = test::fixture("thesis_net.model.h5");
  for (double frac : {0.02, 0.5, 0.97}) {
    std::ifstream in(src, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    bytes.resize(std::size_t(bytes.size() * frac));
    std::ofstream(d / "t.h5", std::ios::binary) << bytes;
    const std::string e = load_error(d / "t.h5");
    BOOST_TEST(!e.empty(), "truncated to " << frac);
  }
}

BOOST_AUTO_TEST_CASE(other_topology_names_both) {
  const std::string e = load_error(test::fixture("tuned_net.model.h5"));
  BOOST_TEST(contains(e, "does not match the compiled network"));
  BOOST_TEST(contains(e, "layer 0: found 'conv2d(64,5,relu)', expected 'conv2d(32,5,relu)'"));
}

BOOST_AUTO_TEST_CASE(wrong_array_shape) {
  TempDir d;
  const auto p = edited(d, [](hid_t f) {
    H5Ldelete(f, "layers/02_conv2d/bias", H5P_DEFAULT);
    hsize_t n = 31;
    hid_t s = H5Screate_simple(1, &n, nullptr);
    std::vector<float> v(31);
    hid_t ds = H5Dcreate2(f, "layers/02_conv2d/bias", H5T_NATIVE_FLOAT, s, H5P_DEFAULT, H5P_DEFAULT,
                          H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
    H5Sclose(s);
  });
  BOOST_TEST(contains(load_error(p), "layer 02_conv2d: bias has shape [31], expected [32]"));
}

BOOST_AUTO_TEST_CASE(missing_layer_group) {
  TempDir d;
  const auto p = edited(d, [](hid_t f) { H5Ldelete(f, "layers/07_batchnorm", H5P_DEFAULT); });
  BOOST_TEST(contains(load_error(p), "missing group 07_batchnorm"));
}

BOOST_AUTO_TEST_CASE(nan_weight) {
  TempDir d;
  const auto p = edited(d, [](hid_t f) {
    hid_t ds = H5Dopen2(f, "layers/19_dense/kernel", H5P_DEFAULT);
    std::vector<float> v(2048 * 128);
    H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    v[1234] = std::nanf("");
    H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
  });
  BOOST_TEST(contains(load_error(p), "layer 19_dense kernel contains a non-finite value"));
  BOOST_TEST(load_error(p).rfind(p + ": ", 0) == 0u, load_error(p)); // it names the file
}

// A negative variance used to load and make every probability NaN (every window "No Contact").
BOOST_AUTO_TEST_CASE(negative_variance) {
  TempDir d;
  const auto p = edited(d, [](hid_t f) {
    hid_t ds = H5Dopen2(f, "layers/07_batchnorm/moving_variance", H5P_DEFAULT);
    std::vector<float> v(64);
    BOOST_REQUIRE(H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
    v[5] = -0.5f;
    H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
  });
  const std::string e = load_error(p);
  BOOST_TEST(contains(e, p + ": layer 07_batchnorm moving_variance holds a negative value"), e);
}

// Metadata that shapes the inputs parses strictly, names the file, and refuses values the
// pipeline cannot apply (tiles=0 died of SIGFPE in OpenCV; window_lead "abc" was read as 0).
BOOST_AUTO_TEST_CASE(bad_input_metadata) {
  const std::string f = "m.h5";
  auto error = [&](const std::map<std::string, std::string>& md) {
    try {
      (void)recipe_of(md, {}, f);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  BOOST_TEST(error({}) == "no error");
  BOOST_TEST(error({{"preprocess", "size=32;clahe=1;clip_limit=40;tiles=8"},
                    {"window_lead", "90"}}) == "no error");
  BOOST_TEST(contains(error({{"preprocess", "size=32;clahe=1;clip_limit=40;tiles=0"}}),
                      "m.h5: CLAHE tiles 0 is not in 1..32"));
  BOOST_TEST(contains(error({{"preprocess", "size=32;tiles=8x"}}), "m.h5: preprocess"));
  BOOST_TEST(contains(error({{"preprocess", "size=32;tiles=8x"}}), "'8x' is not an integer"));
  BOOST_TEST(contains(error({{"preprocess", "clip_limit=nan"}}), "'nan' is not a finite number"));
  BOOST_TEST(contains(error({{"preprocess", "clip_limit=-1"}}), "clip limit"));
  BOOST_TEST(contains(error({{"preprocess", "size=0"}}), "size 0 is not in 1..1024"));
  BOOST_TEST(
      contains(error({{"window_lead", "abc"}}), "m.h5: window_lead: 'abc' is not an integer"));
  BOOST_TEST(contains(error({{"window_lead", "100"}}), "m.h5: window_lead 100 is not in [0, 100)"));
  // The window's length (--window-ms): recorded when it is not 100 ms, 8 to 128 samples.
  BOOST_TEST(error({{"window_ms", "200"}, {"window_lead", "190"}, {"sample_rate_hz", "100"}}) ==
             "no error");
  BOOST_TEST(error({{"window_ms", "50"}, {"sample_rate_hz", "100"}, {"window_lead", "40"}}) ==
             "m.h5: a window of 50 ms at 100 Hz is 5 samples; a window holds 8 to 128 "
             "(--window-ms)");
  BOOST_TEST(error({{"window_ms", "200"}, {"window_lead", "200"}}) ==
             "m.h5: window_lead 200 is not in [0, 200)");
  ModelRecipe r =
      recipe_of({{"window_ms", "200"}, {"window_lead", "190"}, {"sample_rate_hz", "100"}},
                {"No Contact", "Collision"}, f);
  BOOST_TEST(r.window.length == 20);
  BOOST_TEST(r.window.lead == 19);
  BOOST_TEST(to_metadata(r).at("window_ms") == "200");
  BOOST_TEST((recipe_of(to_metadata(r), r.classes, f) == r));
  BOOST_TEST(to_metadata(recipe_of({}, {}, f)).count("window_ms") == 0u); // 100 ms: as before
}

BOOST_AUTO_TEST_CASE(wrong_version_and_format) {
  TempDir d;
  auto set_version = [](hid_t f) {
    H5Adelete(f, "version");
    h5::write_numeric_attrs<std::int64_t>(f, "version", {2}, true, "");
  };
  BOOST_TEST(contains(load_error(edited(d, set_version)), "unsupported model format version 2"));
  auto set_format = [](hid_t f) {
    H5Adelete(f, "format");
    h5::write_string_attr(f, "format", "keras", "");
  };
  BOOST_TEST(contains(load_error(edited(d, set_format)), "not a cacc model file"));
}

BOOST_AUTO_TEST_CASE(wrong_activation) {
  TempDir d;
  const auto p = edited(d, [](hid_t f) {
    hid_t g = H5Gopen2(f, "layers/00_conv2d", H5P_DEFAULT);
    H5Adelete(g, "activation");
    h5::write_string_attr(g, "activation", "linear", "");
    H5Gclose(g);
  });
  BOOST_TEST(contains(load_error(p), "layer 00_conv2d: activation is 'linear', expected 'relu'"));
}

BOOST_AUTO_TEST_CASE(save_never_leaves_half_a_file) {
  TempDir d;
  const std::string p = d / "m.h5";
  std::ofstream(p) << "previous contents";
  auto w = Weights::zeros(Net::topology());
  w.layers[0].arrays[0][5] = std::nanf("");
  BOOST_CHECK_THROW(io::save_model(p, Net::topology(), w, {"a", "b", "c"}), Error);
  std::ifstream in(p);
  std::string s;
  std::getline(in, s);
  BOOST_TEST(s == "previous contents");
  BOOST_TEST(std::distance(fs::directory_iterator(d.path), fs::directory_iterator{}) == 1);
}

BOOST_AUTO_TEST_SUITE_END()
