# supertwist::core, the umbrella for library users (find_package(supertwist) then link
# supertwist::core): the controller and everything it needs -- math, control, the reference
# trajectories and the baseline controllers. No sources of its own; each area is its own target
# (lib/CMakeLists.txt lists them).
add_library(supertwist_core INTERFACE)
add_library(supertwist::core ALIAS supertwist_core)
set_target_properties(supertwist_core PROPERTIES EXPORT_NAME core)
target_link_libraries(supertwist_core INTERFACE supertwist::math supertwist::control supertwist::reference supertwist::baselines)
supertwist_install(supertwist_core core)
