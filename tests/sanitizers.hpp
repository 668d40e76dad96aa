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

// A workload (samples, grid steps, runs) for a test whose assertions hold for any size: `divisor`
// times smaller under the sanitizers, which run the library 10-20x slower. Their memory and UB
// checks see the same code paths; the release build keeps the statistical weight.
constexpr int sanitizer_scaled(int release_count, int divisor = 5) {
  return DYRA_UNDER_ASAN ? (release_count + divisor - 1) / divisor : release_count;
}
