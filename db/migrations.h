#pragma once
// The results database's schema, as an ordered list of migrations. Migration k (1-based)
// takes a database from user_version k-1 to k; a database is never changed by hand.
#include <vector>

namespace crosscut::db {

struct Migration {
  int version;
  const char* description;
  const char* sql;
};

const std::vector<Migration>& Migrations();

}  // namespace crosscut::db
