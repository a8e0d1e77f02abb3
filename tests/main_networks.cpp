#define BOOST_TEST_MODULE networks
#include <boost/test/unit_test.hpp>
