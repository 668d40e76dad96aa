// Checkpoints of an interrupted run (a qstudy's or a design's OUT.partial), read to resume.
#include "dyra/io/design_setup.hpp"
#include "dyra/io/q_study_csv.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dyra::fuzz::text_of(data, size);
  dyra::fuzz::expect_clear_outcome(
      [&] { (void)dyra::parse_q_study_partial(text, "fuzz.partial", "# dyra qstudy partial: fuzz", 10.0); });
  dyra::fuzz::expect_clear_outcome(
      [&] { (void)dyra::parse_design_partial(text, "fuzz.partial", "# dyra design partial: fuzz"); });
  return 0;
}
