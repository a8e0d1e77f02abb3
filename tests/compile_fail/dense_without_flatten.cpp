// Must not compile: a Dense layer straight after a 2-D convolution.
#include "cacc/inference.hpp"
using Bad = cacc::Sequential<cacc::Input<8, 8, 3>, cacc::Conv2D<4, 3>, cacc::Dense<3>>;
static_assert(Bad::depth == 2);
int main() { return 0; }
