// Must not compile: 'same' padding needs an odd kernel.
#include "cacc/inference.hpp"
using Bad = cacc::Sequential<cacc::Input<8, 8, 3>, cacc::Conv2D<4, 4>>;
static_assert(Bad::depth == 1);
int main() { return 0; }
