# Math: scalar types (Eigen), rotations and Euler angles, sign/sig/clamp helpers, the drag model and
# the argument checks every params struct uses and the field tables (field_table.hpp) they state
# their keys, units and ranges in. Depends on nothing but Eigen.
supertwist_add_library(supertwist_math math
  rotation.cpp
  PUBLIC_DEPS Eigen3::Eigen)
supertwist_install(supertwist_math core)

supertwist_add_test(math_test test/rotation_test.cpp test/scalar_math_test.cpp test/aerodynamics_test.cpp
  LIBS supertwist::math)
