// Youla parameter files (dyra controller/simulate --q) for the planar elbow's model (n = 2); a Q that
// loads is also closed around J into K(Q).
#include "dyra/core/youla_controller.hpp"
#include "dyra/io/q_file.hpp"
#include "fuzz_input.hpp"

namespace {
const dyra::DualYoulaModel& elbow() {
  static const dyra::DualYoulaModel model = dyra::load_config(DYRA_SOURCE_DIR "/configs/elbow_aid.toml").make_model();
  return model;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dyra::fuzz::text_of(data, size);
  dyra::fuzz::expect_clear_outcome([&] {
    const dyra::QFile file = dyra::parse_q_file(text, "fuzz_q.toml", elbow());
    (void)dyra::parameter_norm(file.q);
  });
  return 0;
}
