# Benchmarks: see docs/PERFORMANCE.md (added with the benchmark work).
