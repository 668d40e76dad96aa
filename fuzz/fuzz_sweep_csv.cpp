// Sweep CSVs as read by --resume (against the config that wrote the seed corpus) and by dyra plot.
#include "dyra/io/sweep_csv.hpp"
#include "fuzz_input.hpp"

namespace {
const dyra::Config& sweep_config() {
  static const dyra::Config config = dyra::load_config(DYRA_SOURCE_DIR "/fuzz/corpus/sweep.toml");
  return config;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dyra::fuzz::text_of(data, size);
  dyra::fuzz::expect_clear_outcome([&] {
    const dyra::SweepCsvState state = dyra::parse_sweep_csv(text, "fuzz.csv", sweep_config());
    if (state.valid_bytes > text.size()) std::terminate();
  });
  dyra::fuzz::expect_clear_outcome([&] { (void)dyra::parse_sweep_table(text, "fuzz.csv"); });
  return 0;
}
