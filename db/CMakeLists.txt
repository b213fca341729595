# The results database: schema migrations and typed access; no physics, no RPC.
add_library(crosscut_db STATIC results_db.cpp migrations.cpp)
target_include_directories(crosscut_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_db PUBLIC SQLite::SQLite3 absl::status absl::statusor absl::str_format)
