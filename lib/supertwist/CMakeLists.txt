supertwist_add_library(supertwist_core core
  math/rotation.cpp
  control/vehicle_model.cpp
  control/thrust_loss_observer.cpp
  control/position_controller.cpp
  control/thrust_normalizer.cpp
  control/trajectory.cpp
  control/fault_tolerant_controller.cpp
  control/cascaded_pid_controller.cpp
  control/inertial_sto_controller.cpp
  PUBLIC_DEPS Eigen3::Eigen)
install(TARGETS supertwist_core EXPORT supertwistTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

add_subdirectory(math)
add_subdirectory(control)
add_subdirectory(sim)
add_subdirectory(fault)
add_subdirectory(experiment)
add_subdirectory(mavlink)
