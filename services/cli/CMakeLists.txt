# teleop: the users' one command (docs/cli.md): git-style subcommands over teleop_launch and
# teleop_agent, and the topic tools of a live run. The DDS-free parts (run lookup, the hz/delay
# windows) are a library the unit tests link.
add_library(teleop_cli_core STATIC run_lookup.cpp topic_stats.cpp)
target_include_directories(teleop_cli_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(teleop_cli_core PUBLIC nlohmann_json::nlohmann_json)

add_executable(teleop main.cpp topic_commands.cpp replay_command.cpp source_paths.cpp)
target_link_libraries(teleop PRIVATE teleop_cli_core teleop_dds teleop_dds_raw teleop_dds_types teleop_recording teleop_loop teleop_process CLI11::CLI11)
# teleop view execs Node.js on tools/live_view/server.mjs: installed under P/share/teleop/live_view
# (found from P/bin), else the source tree's (its node_modules from `npm ci`, deploy/setup).
file(RELATIVE_PATH installed_live_view_dir /${CMAKE_INSTALL_BINDIR} /${TELEOP_INSTALL_DATADIR}/live_view)
set_source_files_properties(source_paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "TELEOP_SOURCE_LIVE_VIEW_DIR=\"${PROJECT_SOURCE_DIR}/tools/live_view\";TELEOP_INSTALLED_LIVE_VIEW_DIR=\"${installed_live_view_dir}\";TELEOP_SOURCE_HOSTS_SCRIPT=\"${PROJECT_SOURCE_DIR}/deploy/hosts\"")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/live_view/ DESTINATION ${TELEOP_INSTALL_DATADIR}/live_view
  PATTERN ".gitignore" EXCLUDE)
