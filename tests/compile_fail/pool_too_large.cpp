// Must not compile: a 3x3 pooling window on a 2x2 input.
#include "cacc/inference.hpp"
using Bad = cacc::Sequential<cacc::Input<2, 2, 3>, cacc::MaxPool2D<3>>;
static_assert(Bad::depth == 1);
int main() { return 0; }
