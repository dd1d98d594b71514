# The performance suite's own code (deploy/bench, benchmarks/bench_report.py): Python's unittest.
# The benchmark tools' smoke runs (label `bench`) check that each runs and writes its JSON; no test
# asserts a rate, latency or jitter.
add_test(NAME Bench.Report COMMAND python3 -m unittest -v test_bench_report WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(Bench.Report PROPERTIES LABELS "unit;bench")
