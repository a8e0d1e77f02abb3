// Must not compile: a 1-D convolution on a 4x4 image.
#include "cacc/inference.hpp"
using Bad = cacc::Sequential<cacc::Input<4, 4, 3>, cacc::Conv1D<8, 3>>;
static_assert(Bad::depth == 1);
int main() { return 0; }
