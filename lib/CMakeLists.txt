# Library areas, in data-flow order (see docs/design.md):
#   math, control   -> supertwist::core        (pure algorithms, Eigen only)
#   sim, fault      -> supertwist::sim         (6-DOF simulator, inner loop, faults)
#   experiment      -> supertwist::experiment  (scenarios, runner, results; yaml-cpp)
#   mavlink         -> supertwist::mavlink     (MAVLink v2 codec, UDP, PX4 bridge)
add_subdirectory(supertwist)
