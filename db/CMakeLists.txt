# The results database: schema migrations, typed access and the lock of its one
# writer; no physics, no RPC.
add_library(crosscut_db STATIC results_db.cpp loop_store.cpp migrations.cpp file_lock.cpp
  file_checks.cpp)
target_include_directories(crosscut_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_db PUBLIC SQLite::SQLite3 absl::status absl::statusor absl::str_format)
