# Benchmarks (run on request, never as timed unit tests). See bench/README in the issue tracker.
