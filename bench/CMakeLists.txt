# Benchmarks: built with the project, run by hand (see docs/PERFORMANCE.md).
