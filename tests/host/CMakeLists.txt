# The live host's parts alone: the alarm list, the event log and the trend buffer
# (tests/host/parts_test.cc; the host as a whole is tested through web/, live/ and recovery/).
gradeflow_test(host_parts_test
  SOURCES parts_test.cc
  LIBS gradeflow_host)
