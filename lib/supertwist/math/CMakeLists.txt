supertwist_add_test(math_test test/rotation_test.cpp test/scalar_math_test.cpp test/aerodynamics_test.cpp
  LIBS supertwist::core)
