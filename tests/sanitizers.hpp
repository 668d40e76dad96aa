#pragma once
// DYRA_UNDER_ASAN is 1 in an AddressSanitizer build: GCC defines __SANITIZE_ADDRESS__, clang only
// answers __has_feature(address_sanitizer).

#if defined(__SANITIZE_ADDRESS__)
#define DYRA_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DYRA_UNDER_ASAN 1
#endif
#endif
#ifndef DYRA_UNDER_ASAN
#define DYRA_UNDER_ASAN 0
#endif

// A sample count whose only job is to make a run last long enough to be interrupted mid-way: the
// sanitizer build runs the engine 20-30x slower, so a tenth of it lasts longer there than the full
// count in a release build.
constexpr int interruptible_samples(int release_samples) {
  return DYRA_UNDER_ASAN ? release_samples / 10 : release_samples;
}
