# The flight record shared by the experiment (`run`) and the bridge (`fly`): the log rows
# (flight_log.hpp), a row from a controller step (log_row.hpp: it reads control's reference and
# command types), the text of log.csv (log_csv.hpp) and the shortest round-trip number format
# every file supertwist writes uses (number_format.hpp).
supertwist_add_library(supertwist_record record
  log_csv.cpp
  log_row.cpp
  PUBLIC_DEPS supertwist::math supertwist::control)
supertwist_install(supertwist_record record)

supertwist_add_test(record_test
  test/flight_log_test.cpp
  test/log_csv_test.cpp
  LIBS supertwist::record)
