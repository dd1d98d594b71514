# The targets this project defines, found by walking its directories: the one walk behind the
# build settings (cmake/build_speed.cmake) and the installed package (cmake/package.cmake), so that a
# new library or executable needs no line of its own in either.
include_guard(GLOBAL)

# Sets `out_var` to every target defined in `dir` and the directories below it (add_subdirectory
# order, imported targets excluded).
function(teleop_targets_under dir out_var)
  set(found "")
  set(pending ${dir})
  while(pending)
    list(POP_FRONT pending current)
    get_property(subdirs DIRECTORY ${current} PROPERTY SUBDIRECTORIES)
    list(APPEND pending ${subdirs})
    get_property(targets DIRECTORY ${current} PROPERTY BUILDSYSTEM_TARGETS)
    list(APPEND found ${targets})
  endwhile()
  set(${out_var} ${found} PARENT_SCOPE)
endfunction()
