// A trial trainer: cacc-train's command line over one candidate network, the type
// cacc::tune::Candidate of the header CACC_CANDIDATE_HEADER (cacc-tune generates it and compiles
// this file once per candidate; docs/tuning.md).
#ifndef CACC_CANDIDATE_HEADER
#define CACC_CANDIDATE_HEADER "tune/example_candidate.hpp"
#endif
#include CACC_CANDIDATE_HEADER

#include "cacc/jobs/net_ops.hpp"
#include "common/train_main.hpp"

int main(int argc, char** argv) {
  const cacc::jobs::TrainNet nets[] = {
      cacc::jobs::train_net<cacc::tune::Candidate>("candidate", cacc::tune::candidate_type)};
  return cacc::apps::train_main(argc, argv, nets,
                                std::string("cacc-trial: train the candidate network ") +
                                    cacc::tune::candidate_name + " (cacc-train's flags)");
}
