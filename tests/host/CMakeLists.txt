# The live host's parts alone: the alarm list, the event log, the trend buffer, the journal
# (tests/host/parts_test.cc; the host as a whole is tested through web/, live/ and recovery/).
gradeflow_test(host_parts_test
  SOURCES parts_test.cc
  LIBS gradeflow_host)
# The live core's typed replies and snapshots (host/views.h), on simulated time.
gradeflow_test(host_views_test
  SOURCES views_test.cc
  LIBS gradeflow_host)
# The recovery journal's document and its writer thread (host/journal.h, journal_writer.h).
gradeflow_test(host_journal_test
  SOURCES journal_test.cc
  LIBS gradeflow_host)
