# The durable-records store: tests/store/store_test.cc (the raw SQLite API plays the attacker).
gradeflow_test(store_test
  SOURCES store_test.cc
  LIBS gradeflow_store gradeflow_sqlite3 gradeflow_sodium)
