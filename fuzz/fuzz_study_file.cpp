// Study configs for dyra qstudy (configs/fig9*.toml).
#include "dyra/io/study_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dyra::fuzz::text_of(data, size);
  dyra::fuzz::expect_clear_outcome([&] { (void)dyra::parse_study_file(text, "fuzz_study.toml"); });
  return 0;
}
