#include "nav/journal_check.hpp"

#include <sqlite3.h>

#include <cstdio>
#include <memory>

namespace tofnav::nav::detail {
namespace {

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
using Db = std::unique_ptr<sqlite3, DbCloser>;

/// The rows of a one-column query, joined by `,`; false when the query fails.
bool column_rows(sqlite3* db, const std::string& sql, std::string& out) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) return false;
  int rc;
  out.clear();
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    out += (out.empty() ? "" : ",") + std::string(text ? text : "");
  }
  sqlite3_finalize(stmt);
  return rc == SQLITE_DONE;
}

/// "table(col,col,...);..." for every table, by name: what the schema check compares.
bool schema_signature(sqlite3* db, std::string& out) {
  std::string tables;
  if (!column_rows(db, "SELECT name FROM sqlite_master WHERE type='table' ORDER BY name", tables))
    return false;
  out.clear();
  std::size_t begin = 0;
  while (begin < tables.size()) {
    std::size_t end = tables.find(',', begin);
    if (end == std::string::npos) end = tables.size();
    const std::string table = tables.substr(begin, end - begin);
    std::string columns;
    char* quoted = sqlite3_mprintf("SELECT name FROM pragma_table_info(%Q)", table.c_str());
    const bool ok = column_rows(db, quoted, columns);
    sqlite3_free(quoted);
    if (!ok) return false;
    out += table + "(" + columns + ");";
    begin = end + 1;
  }
  return true;
}

std::string sqlite_problem(sqlite3* db, int rc) {
  if ((rc & 0xff) == SQLITE_NOTADB)
    return "not a tofnav journal (the file is not an SQLite database)";
  if ((rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED)
    return "the journal is locked by another process (is another tofnav session writing to it?)";
  return db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
}

bool query_int(sqlite3* db, const char* sql, std::int64_t& out, int& rc) {
  sqlite3_stmt* stmt = nullptr;
  rc = sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr);
  if (rc != SQLITE_OK) return false;
  rc = sqlite3_step(stmt);
  if (rc == SQLITE_ROW) out = sqlite3_column_int64(stmt, 0);
  sqlite3_finalize(stmt);
  return rc == SQLITE_ROW;
}

}  // namespace

Status check_journal_file(const std::filesystem::path& path, const JournalIdentity& identity,
                          bool empty_ok) {
  const auto problem = [&](const std::string& what) { return fail(path.string() + ": " + what); };
  sqlite3* raw = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
  Db db(raw);
  if (rc != SQLITE_OK) return problem(sqlite_problem(raw, rc));
  sqlite3_busy_timeout(raw, 300);
  std::int64_t app = 0, version = 0, tables = 0;
  if (!query_int(raw, "PRAGMA application_id", app, rc) ||
      !query_int(raw, "PRAGMA user_version", version, rc) ||
      !query_int(raw, "SELECT count(*) FROM sqlite_master", tables, rc))
    return problem(sqlite_problem(raw, rc));
  if (app == 0 && version == 0 && tables == 0) {
    if (empty_ok) return ok_status();
    return problem("empty file, not a tofnav journal");
  }
  if (app != identity.application_id) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "not a tofnav journal (SQLite application_id 0x%08llx)",
                  static_cast<unsigned long long>(app));
    return problem(buf);
  }
  if (version != identity.schema_version) {
    return problem("journal schema version " + std::to_string(version) +
                   ", this tofnav reads version " + std::to_string(identity.schema_version));
  }
  std::string found, expected;
  if (!schema_signature(raw, found)) return problem(sqlite_problem(raw, sqlite3_errcode(raw)));
  sqlite3* memory = nullptr;
  sqlite3_open(":memory:", &memory);
  Db reference(memory);
  if (sqlite3_exec(memory, identity.schema_sql, nullptr, nullptr, nullptr) != SQLITE_OK ||
      !schema_signature(memory, expected))
    return problem("cannot build the reference schema");
  if (found != expected) return problem("not the tofnav journal schema (tables " + found + ")");
  return ok_status();
}

}  // namespace tofnav::nav::detail
