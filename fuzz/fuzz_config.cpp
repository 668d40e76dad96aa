// dyra configs: the TOML text, then (after a line "%%") one --set override per line. A config that
// loads is also built into its model, as every command does next.
#include "dyra/io/config.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = dyra::fuzz::text_of(data, size);
  std::string text = input;
  std::vector<std::string> overrides;
  if (const auto split = input.find("\n%%\n"); split != std::string::npos) {
    text = input.substr(0, split);
    std::string rest = input.substr(split + 4);
    for (std::size_t at = 0; at <= rest.size() && overrides.size() < 8;) {
      const std::size_t end = rest.find('\n', at);
      overrides.push_back(rest.substr(at, end == std::string::npos ? std::string::npos : end - at));
      if (end == std::string::npos) break;
      at = end + 1;
    }
  }
  dyra::fuzz::expect_clear_outcome([&] {
    const dyra::Config config = dyra::parse_config(text, "fuzz.toml", overrides);
    if (config.plant.dof <= 8) (void)config.make_model();
  });
  return 0;
}
