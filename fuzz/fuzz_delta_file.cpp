// Delta files (dyra eval --delta): the first byte picks the structure (n = 1..3, all or one Psi row).
#include "dyra/io/delta_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int n = 1 + data[0] % 3;
  const bool general = (data[0] / 3) % 2 == 1;
  const dyra::Index psi_rows = (data[0] / 6) % 2 == 0 ? n : 1;
  const dyra::UncertaintyStructure structure = dyra::manipulator_uncertainty(n, psi_rows, general ? 2 * n + 1 : n + 1);
  const std::string text = dyra::fuzz::text_of(data + 1, size - 1);
  dyra::fuzz::expect_clear_outcome([&] {
    const dyra::Matrix delta = dyra::parse_delta_text(text, "fuzz.delta", structure);
    (void)dyra::block_norms(structure, delta);
  });
  return 0;
}
