# Benchmarks are built by default and run by hand (see bench/README.md); they are not tests.
