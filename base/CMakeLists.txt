# The bottom layer: text (names, numbers read and written), whole files read and written
# atomically, value types and the tag catalog. It uses nothing of the project.
add_library(gradeflow_base file.cc text.cc value_type.cc)
target_include_directories(gradeflow_base PUBLIC ${PROJECT_SOURCE_DIR})
gradeflow_target(gradeflow_base)
