// The real-time loops of every catalogue network (cacc/registry/loops.hpp), instantiated once
// for the programs that run them. The counting allocator replaces these programs' operator new
// and malloc, so that the loop's heap allocations are counted: every program that runs the loop
// links this file, and only once.
#include "cacc/realtime/counting_allocator.hpp"
#include "cacc/registry/instantiate.hpp"

CACC_REGISTRY_LOOPS(&cacc::rt::start_counting_allocations, &cacc::rt::stop_counting_allocations)
