// docs/db.md lists every column of every view, in the schema's order: dashboards are
// written from that page, so a column the schema adds or renames must reach it.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "db/results_db.h"

namespace crosscut::db {
namespace {

// Each view's columns, as SQLite sees them in a freshly migrated file.
std::map<std::string, std::vector<std::string>> ViewColumns(const std::string& path) {
  std::map<std::string, std::vector<std::string>> views;
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* names = nullptr;
  sqlite3_prepare_v2(db, "SELECT name FROM sqlite_master WHERE type = 'view'", -1, &names, nullptr);
  while (sqlite3_step(names) == SQLITE_ROW) {
    const std::string view = reinterpret_cast<const char*>(sqlite3_column_text(names, 0));
    sqlite3_stmt* info = nullptr;
    sqlite3_prepare_v2(db, ("PRAGMA table_info(" + view + ")").c_str(), -1, &info, nullptr);
    while (sqlite3_step(info) == SQLITE_ROW)
      views[view].push_back(reinterpret_cast<const char*>(sqlite3_column_text(info, 1)));
    sqlite3_finalize(info);
  }
  sqlite3_finalize(names);
  sqlite3_close(db);
  return views;
}

// The rows "| `v_name` | one row per | `a`, `b`, ... |" of docs/db.md: the names in the
// last cell.
std::map<std::string, std::vector<std::string>> DocumentedColumns(const std::string& text) {
  std::map<std::string, std::vector<std::string>> views;
  const std::regex row(R"(^\| `(v_\w+)` \|.*\| ((`\w+`(, )?)+) \|$)");
  const std::regex name(R"(`(\w+)`)");
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    const std::string cell = m[2];
    for (auto it = std::sregex_iterator(cell.begin(), cell.end(), name);
         it != std::sregex_iterator(); ++it)
      views[m[1]].push_back((*it)[1]);
  }
  return views;
}

TEST(SchemaDoc, DbMdListsEveryColumnOfEveryViewInTheSchemasOrder) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("crosscut_schema_doc_" + std::to_string(::getpid()) + ".db"))
                               .string();
  std::filesystem::remove(path);
  {
    auto db = ResultsDb::Open(path);
    ASSERT_TRUE(db.ok()) << db.status();
  }
  const auto schema = ViewColumns(path);
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  std::ifstream in(std::string(CROSSCUT_SOURCE_DIR) + "/docs/db.md");
  ASSERT_TRUE(in) << "docs/db.md not found";
  std::stringstream text;
  text << in.rdbuf();
  const auto documented = DocumentedColumns(text.str());
  ASSERT_EQ(schema.size(), 8u);
  for (const auto& [view, columns] : schema) {
    ASSERT_TRUE(documented.count(view)) << view << " has no row in docs/db.md";
    EXPECT_EQ(documented.at(view), columns) << view;
  }
  EXPECT_EQ(documented.size(), schema.size());
}

}  // namespace
}  // namespace crosscut::db
