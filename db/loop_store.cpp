// The loop's records in the results database: measurement sets, model versions and
// comparisons (see loop_records.h).
#include <cmath>

#include "absl/strings/str_format.h"
#include "db/results_db.h"
#include "db/sqlite_statement.h"

namespace crosscut::db {
namespace {

using sqlite::Statement;
using sqlite::Transaction;

Statement& BindOptional(Statement& q, const std::optional<double>& v) {
  return v && std::isfinite(*v) ? q.Bind(*v) : q.BindNull();
}

std::optional<double> OptionalReal(const Statement& q, int col) {
  if (q.IsNull(col)) return std::nullopt;
  return q.Real(col);
}

std::optional<std::string> OptionalText(const Statement& q, int col) {
  if (q.IsNull(col)) return std::nullopt;
  return q.Text(col);
}

}  // namespace

absl::Status ResultsDb::ImportMeasurements(const MeasurementSet& set) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  {
    Statement taken(db_, "SELECT 1 FROM measurement_sets WHERE name = ?");
    taken.Bind(set.name);
    if (taken.Step()) {
      return absl::AlreadyExistsError(absl::StrFormat(
          "measurements: a set named '%s' is stored already; import under another --name",
          set.name));
    }
    if (!taken.status().ok()) return taken.status();
  }
  Statement insert_set(db_, "INSERT INTO measurement_sets (name, source_file) VALUES (?, ?)");
  insert_set.Bind(set.name).Bind(set.source_file);
  if (absl::Status s = insert_set.Run(); !s.ok()) return s;
  const int64_t set_id = sqlite3_last_insert_rowid(db_);
  for (size_t k = 0; k < set.rows.size(); ++k) {
    const MeasurementRow& r = set.rows[k];
    Statement dup(db_,
                  "SELECT line FROM measurements WHERE set_id = ? AND scenario = ? AND "
                  "condition = ? AND observable = ?");
    dup.Bind(set_id).Bind(r.scenario).Bind(r.condition).Bind(r.observable);
    if (dup.Step()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s:%d: observable=%s must be measured once per condition: line %d has %s at "
          "condition '%s' already",
          set.source_file, r.line, r.observable, dup.Int(0), r.observable, r.condition));
    }
    Statement q(db_,
                "INSERT INTO measurements (set_id, row_index, line, scenario, condition, "
                "observable, value, sd, repeats, unit, source) VALUES (?,?,?,?,?,?,?,?,?,?,?)");
    q.Bind(set_id).Bind(static_cast<int64_t>(k)).Bind(r.line).Bind(r.scenario).Bind(r.condition);
    q.Bind(r.observable).Bind(r.value).Bind(r.sd).Bind(r.repeats).Bind(r.unit).Bind(r.source);
    if (absl::Status s = q.Run(); !s.ok()) return s;
  }
  return tx.Commit();
}

absl::StatusOr<std::vector<MeasurementSet>> ResultsDb::ListMeasurementSets() {
  std::lock_guard lock(mutex_);
  Statement q(db_, "SELECT name, source_file, imported_at FROM measurement_sets ORDER BY id");
  std::vector<MeasurementSet> out;
  while (q.Step()) out.push_back({q.Text(0), q.Text(1), q.Text(2), {}});
  if (!q.status().ok()) return q.status();
  return out;
}

absl::StatusOr<MeasurementSet> ResultsDb::GetMeasurementSet(const std::string& name) {
  std::lock_guard lock(mutex_);
  Statement head(db_, "SELECT id, source_file, imported_at FROM measurement_sets WHERE name = ?");
  head.Bind(name);
  if (!head.Step()) {
    if (!head.status().ok()) return head.status();
    return absl::NotFoundError(absl::StrFormat(
        "measurements: no set named '%s' (crosscut measurements list shows the sets)", name));
  }
  MeasurementSet set{name, head.Text(1), head.Text(2), {}};
  Statement q(db_,
              "SELECT line, scenario, condition, observable, value, sd, repeats, unit, source "
              "FROM measurements WHERE set_id = ? ORDER BY row_index");
  q.Bind(head.Int(0));
  while (q.Step()) {
    set.rows.push_back({q.Int(0), q.Text(1), q.Text(2), q.Text(3), q.Real(4), q.Real(5), q.Int(6),
                        q.Text(7), q.Text(8)});
  }
  if (!q.status().ok()) return q.status();
  return set;
}

absl::Status ResultsDb::SaveModelVersion(const ModelVersion& version) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  Statement taken(db_, "SELECT spec FROM model_versions WHERE name = ?");
  taken.Bind(version.name);
  if (taken.Step()) {
    return absl::AlreadyExistsError(absl::StrFormat(
        "model save: a version named '%s' exists already (a version is never changed: save "
        "the new spec under a new name with --parent %s)",
        version.name, version.name));
  }
  if (version.parent) {
    Statement parent(db_, "SELECT 1 FROM model_versions WHERE name = ?");
    parent.Bind(*version.parent);
    if (!parent.Step()) {
      if (!parent.status().ok()) return parent.status();
      return absl::NotFoundError(absl::StrFormat(
          "model save: --parent=%s must be a saved version (crosscut model list)", *version.parent));
    }
  }
  Statement q(db_, "INSERT INTO model_versions (name, spec, parent, note) VALUES (?, ?, ?, ?)");
  q.Bind(version.name).Bind(version.spec);
  if (version.parent) {
    q.Bind(*version.parent);
  } else {
    q.BindNull();
  }
  q.Bind(version.note);
  if (absl::Status s = q.Run(); !s.ok()) return s;
  return tx.Commit();
}

absl::StatusOr<std::vector<ModelVersion>> ResultsDb::ListModelVersions() {
  std::lock_guard lock(mutex_);
  Statement q(db_, "SELECT name, spec, parent, note, created_at FROM model_versions ORDER BY id");
  std::vector<ModelVersion> out;
  while (q.Step()) out.push_back({q.Text(0), q.Text(1), OptionalText(q, 2), q.Text(3), q.Text(4)});
  if (!q.status().ok()) return q.status();
  return out;
}

absl::StatusOr<ModelVersion> ResultsDb::GetModelVersion(const std::string& name) {
  std::lock_guard lock(mutex_);
  Statement q(db_, "SELECT name, spec, parent, note, created_at FROM model_versions WHERE name = ?");
  q.Bind(name);
  if (q.Step()) return ModelVersion{q.Text(0), q.Text(1), OptionalText(q, 2), q.Text(3), q.Text(4)};
  if (!q.status().ok()) return q.status();
  return absl::NotFoundError(absl::StrFormat(
      "model: no version named '%s' (crosscut model list shows them; crosscut model save adds one)",
      name));
}

absl::StatusOr<int64_t> ResultsDb::RecordComparison(const Comparison& c) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  for (const auto& [table, name] : {std::pair<const char*, const std::string&>{"model_versions", c.model},
                                    {"measurement_sets", c.measurement_set}}) {
    Statement known(db_, absl::StrFormat("SELECT 1 FROM %s WHERE name = ?", table).c_str());
    known.Bind(name);
    if (known.Step()) continue;
    if (!known.status().ok()) return known.status();
    return absl::NotFoundError(absl::StrFormat(
        "comparison: %s '%s' is not stored (a comparison names a stored model version and set)",
        table == std::string("model_versions") ? "model version" : "measurement set", name));
  }
  Statement q(db_,
              "INSERT INTO comparisons (model, measurement_set, scale, kernel_version, "
              "replicates, sweep_id, chi2, dof) VALUES (?,?,?,?,?,?,?,?)");
  q.Bind(c.model).Bind(c.measurement_set).Bind(c.scale).Bind(c.kernel_version).Bind(c.replicates);
  if (c.sweep_id) {
    q.Bind(*c.sweep_id);
  } else {
    q.BindNull();
  }
  q.Bind(c.chi2).Bind(c.dof);
  if (absl::Status s = q.Run(); !s.ok()) return s;
  const int64_t id = sqlite3_last_insert_rowid(db_);
  for (size_t k = 0; k < c.rows.size(); ++k) {
    const ComparisonRow& r = c.rows[k];
    Statement row(db_,
                  "INSERT INTO comparison_rows (comparison_id, row_index, scenario, condition, "
                  "observable, measured, sd, repeats, u, predicted, se, n, z) "
                  "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)");
    row.Bind(id).Bind(static_cast<int64_t>(k)).Bind(r.scenario).Bind(r.condition).Bind(r.observable);
    row.Bind(r.measured).Bind(r.sd).Bind(r.repeats).Bind(r.u);
    BindOptional(row, r.predicted);
    BindOptional(row, r.se);
    row.Bind(r.n);
    BindOptional(row, r.z);
    if (absl::Status s = row.Run(); !s.ok()) return s;
  }
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return id;
}

absl::StatusOr<Comparison> ResultsDb::GetComparison(int64_t id) {
  std::lock_guard lock(mutex_);
  Statement q(db_,
              "SELECT model, measurement_set, scale, kernel_version, replicates, sweep_id, chi2, "
              "dof, created_at FROM comparisons WHERE id = ?");
  q.Bind(id);
  if (!q.Step()) {
    if (!q.status().ok()) return q.status();
    return absl::NotFoundError(absl::StrFormat("comparison %d: no such comparison", id));
  }
  Comparison c;
  c.id = id;
  c.model = q.Text(0);
  c.measurement_set = q.Text(1);
  c.scale = q.Text(2);
  c.kernel_version = q.Text(3);
  c.replicates = q.Int(4);
  if (!q.IsNull(5)) c.sweep_id = q.Int(5);
  c.chi2 = q.Real(6);
  c.dof = q.Int(7);
  c.created_at = q.Text(8);
  Statement rows(db_,
                 "SELECT scenario, condition, observable, measured, sd, repeats, u, predicted, se, "
                 "n, z FROM comparison_rows WHERE comparison_id = ? ORDER BY row_index");
  rows.Bind(id);
  while (rows.Step()) {
    c.rows.push_back({rows.Text(0), rows.Text(1), rows.Text(2), rows.Real(3), rows.Real(4),
                      rows.Int(5), rows.Real(6), OptionalReal(rows, 7), OptionalReal(rows, 8),
                      OptionalReal(rows, 10), rows.Int(9)});
  }
  if (!rows.status().ok()) return rows.status();
  return c;
}

absl::StatusOr<std::vector<ComparisonSummary>> ResultsDb::ListComparisons(
    const std::string& measurement_set) {
  std::lock_guard lock(mutex_);
  Statement q(db_,
              "SELECT comparison_id, model, parent, model_created_at, measurement_set, scale, "
              "kernel_version, chi2, dof, created_at FROM v_comparisons v "
              "WHERE ? = '' OR measurement_set = ? "
              "ORDER BY (SELECT id FROM model_versions m WHERE m.name = v.model), comparison_id");
  q.Bind(measurement_set).Bind(measurement_set);
  std::vector<ComparisonSummary> out;
  while (q.Step()) {
    out.push_back({q.Int(0), q.Text(1), OptionalText(q, 2), q.Text(3), q.Text(4), q.Text(5),
                   q.Text(6), q.Real(7), q.Int(8), q.Text(9)});
  }
  if (!q.status().ok()) return q.status();
  return out;
}

}  // namespace crosscut::db
