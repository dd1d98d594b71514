# Delay sweeps (deploy/sweep_tool, Python's unittest, no matplotlib, no runs): the sweep file's grid and
# validation, a point's scenario, the rows, the stability verdict and the CSV/JSON files.
set(sweep_tests ${PROJECT_SOURCE_DIR}/deploy/sweep_tool/tests)
add_test(NAME Sweep.Spec COMMAND python3 -m unittest -v test_spec WORKING_DIRECTORY ${sweep_tests})
add_test(NAME Sweep.Variant COMMAND python3 -m unittest -v test_variant WORKING_DIRECTORY ${sweep_tests})
add_test(NAME Sweep.Rows COMMAND python3 -m unittest -v test_rows WORKING_DIRECTORY ${sweep_tests})
set_tests_properties(Sweep.Spec Sweep.Variant Sweep.Rows PROPERTIES LABELS "unit;sweep" TIMEOUT 120)
