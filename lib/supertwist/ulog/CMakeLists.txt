# ULog: a streaming reader of PX4's flight log format (header, flag bits, formats with nested types
# and arrays, subscriptions, typed data, info, parameters, logged strings, dropouts, sync). Depends
# on nothing but the standard library.
supertwist_add_library(supertwist_ulog ulog
  ulog.cpp)

supertwist_add_test(ulog_test
  test/ulog_test.cpp
  test/ulog_samples_test.cpp
  LIBS supertwist::ulog)
# The PX4 sample logs the sample tests read (skipped when the folder is absent).
set(SUPERTWIST_ULOG_DATA "${PROJECT_SOURCE_DIR}/../shared/data/ulog" CACHE PATH
    "Folder of the PX4 sample logs the ULog tests read (tests skip when it is absent)")
if(TARGET ulog_test)
  target_compile_definitions(ulog_test PRIVATE SUPERTWIST_ULOG_DATA="${SUPERTWIST_ULOG_DATA}")
endif()
