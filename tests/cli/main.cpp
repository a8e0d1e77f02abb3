// The apps as users run them, one file per program (tests/cli/*.cpp) in one Boost.Test module;
// CTest runs each suite as a test of its own so that the cores share them.
#define BOOST_TEST_MODULE cli
#include <boost/test/unit_test.hpp>
