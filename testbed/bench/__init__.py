"""``python -m testbed.bench <topic>``: benchmarks (not tests), one module per topic."""
