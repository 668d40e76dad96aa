// Design configs for dyra design (configs/design_*.toml).
#include "dyra/io/design_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dyra::fuzz::text_of(data, size);
  dyra::fuzz::expect_clear_outcome([&] { (void)dyra::parse_design_file(text, "fuzz_design.toml"); });
  return 0;
}
