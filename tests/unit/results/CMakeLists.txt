# The results page (deploy/results_page, Python's unittest): its modules on small files, and the page
# rendered by deploy/results from the committed fixture run folders (tests/fixtures/run_folders).
set(results_tests ${PROJECT_SOURCE_DIR}/deploy/results_page/tests)
add_test(NAME ResultsPage.Modules COMMAND python3 -m unittest -v test_collect_tables WORKING_DIRECTORY ${results_tests})
add_test(NAME ResultsPage.Render COMMAND python3 -m unittest -v test_page WORKING_DIRECTORY ${results_tests})
set_tests_properties(ResultsPage.Modules ResultsPage.Render PROPERTIES LABELS "unit;results" TIMEOUT 300)
