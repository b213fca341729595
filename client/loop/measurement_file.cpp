#include "client/loop/measurement_file.h"

#include <map>
#include <tuple>

#include "absl/strings/str_format.h"
#include "dem/io/csv_reader.h"

namespace crosscut {
namespace {

using dem::CsvRow;
using dem::CsvTable;
using dem::scenario::Measurement;

// The fields every row has: scenario, condition, observable (its scenario prefix
// dropped) and, when the file has the column, unit and source.
absl::Status ReadNames(const CsvTable& table, const CsvRow& row, Measurement* m) {
  m->file = table.source();
  m->line = row.line;
  m->scenario = table.Cell(row, "scenario");
  m->observable = table.Cell(row, "observable");
  const std::string prefix = m->scenario + ".";
  if (m->observable.rfind(prefix, 0) == 0) m->observable = m->observable.substr(prefix.size());
  m->unit = table.Cell(row, "unit");
  m->source = table.Cell(row, "source");
  absl::StatusOr<dem::scenario::Condition> condition =
      dem::scenario::ParseCondition(table.Cell(row, "condition"));
  if (!condition.ok()) return table.Error(row, std::string(condition.status().message()));
  m->condition = *condition;
  return absl::OkStatus();
}

// The second row of a condition + observable names the first's line.
absl::Status CheckOnce(const CsvTable& table, const CsvRow& row, const Measurement& m,
                       std::map<std::tuple<std::string, std::string, std::string>, int64_t>* seen) {
  const auto key =
      std::tuple(m.scenario, dem::scenario::ConditionText(m.condition), m.observable);
  const auto [it, fresh] = seen->emplace(key, row.line);
  if (fresh) return absl::OkStatus();
  return table.Error(row, absl::StrFormat(
                              "observable=%s must be measured once per condition: line %d has "
                              "%s.%s at condition '%s' already",
                              m.observable, it->second, m.scenario, m.observable,
                              std::get<1>(key)));
}

absl::StatusOr<std::vector<Measurement>> ReadMeasurements(const CsvTable& table) {
  std::vector<Measurement> out;
  std::map<std::tuple<std::string, std::string, std::string>, int64_t> seen;
  const dem::scenario::Ore ore = dem::scenario::PaperOre();
  for (const CsvRow& row : table.rows()) {
    Measurement m;
    if (absl::Status s = ReadNames(table, row, &m); !s.ok()) return s;
    if (absl::Status s = table.Number(row, "value", &m.value); !s.ok()) return s;
    if (table.Cell(row, "sd").empty()) {
      return table.Error(row, "sd: missing; every measured value needs its standard deviation");
    }
    if (absl::Status s = table.Number(row, "sd", &m.sd); !s.ok()) return s;
    if (table.HasColumn("repeats") && !table.Cell(row, "repeats").empty()) {
      if (absl::Status s = table.Integer(row, "repeats", 1, 1000000, &m.repeats); !s.ok()) return s;
    }
    if (absl::Status s = dem::scenario::CheckMeasurement(m, ore); !s.ok()) {
      return table.Error(row, std::string(s.message()));
    }
    if (absl::Status s = CheckOnce(table, row, m, &seen); !s.ok()) return s;
    out.push_back(std::move(m));
  }
  if (out.empty()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: no rows: a set must hold at least one measured value", table.source()));
  }
  return out;
}

const std::vector<std::string> kRequired = {"scenario", "observable", "value", "sd", "unit"};
const std::vector<std::string> kOptional = {"condition", "repeats", "source"};

}  // namespace

absl::StatusOr<std::vector<Measurement>> ReadMeasurementFile(const std::string& path) {
  absl::StatusOr<CsvTable> table = CsvTable::ReadFile(path, kRequired, kOptional);
  if (!table.ok()) return table.status();
  return ReadMeasurements(*table);
}

absl::StatusOr<std::vector<Measurement>> ParseMeasurements(const std::string& text,
                                                           const std::string& source) {
  absl::StatusOr<CsvTable> table = CsvTable::Parse(text, source, kRequired, kOptional);
  if (!table.ok()) return table.status();
  return ReadMeasurements(*table);
}

std::string MeasurementCsv(const std::vector<Measurement>& rows) {
  std::string out = "scenario,condition,observable,value,sd,repeats,unit,source\n";
  for (const Measurement& m : rows) {
    out += absl::StrFormat("%s,%s,%s,%.12g,%.12g,%d,%s,%s\n", dem::CsvField(m.scenario),
                           dem::CsvField(dem::scenario::ConditionText(m.condition)),
                           dem::CsvField(m.observable), m.value, m.sd, m.repeats,
                           dem::CsvField(m.unit), dem::CsvField(m.source));
  }
  return out;
}

absl::StatusOr<std::vector<Measurement>> ReadConditionsFile(const std::string& path) {
  absl::StatusOr<CsvTable> table =
      CsvTable::ReadFile(path, {"scenario", "observable"}, {"condition", "unit", "source"});
  if (!table.ok()) return table.status();
  std::vector<Measurement> out;
  std::map<std::tuple<std::string, std::string, std::string>, int64_t> seen;
  const dem::scenario::Ore ore = dem::scenario::PaperOre();
  for (const CsvRow& row : table->rows()) {
    Measurement m;
    if (absl::Status s = ReadNames(*table, row, &m); !s.ok()) return s;
    // The observable's own unit when the file gives none; checked when it does.
    absl::StatusOr<std::vector<dem::scenario::ObservableSpec>> specs =
        dem::scenario::MeasurableObservables(m.scenario, ore);
    if (specs.ok() && m.unit.empty()) {
      for (const auto& spec : *specs)
        if (spec.name == m.observable) m.unit = spec.unit;
    }
    Measurement probe = m;
    probe.sd = 1.0;  // the conditions have no numbers; everything else is checked
    if (absl::Status s = dem::scenario::CheckMeasurement(probe, ore); !s.ok()) {
      return table->Error(row, std::string(s.message()));
    }
    if (absl::Status s = CheckOnce(*table, row, m, &seen); !s.ok()) return s;
    out.push_back(std::move(m));
  }
  if (out.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: no rows: name at least one condition and observable", path));
  }
  return out;
}

absl::StatusOr<std::vector<Measurement>> ReadConditionsFiles(
    const std::vector<std::string>& paths) {
  std::vector<Measurement> out;
  std::map<std::tuple<std::string, std::string, std::string>, const Measurement*> first;
  for (const std::string& path : paths) {
    absl::StatusOr<std::vector<Measurement>> rows = ReadConditionsFile(path);
    if (!rows.ok()) return rows.status();
    out.insert(out.end(), rows->begin(), rows->end());
  }
  for (const Measurement& m : out) {
    const auto key =
        std::tuple(m.scenario, dem::scenario::ConditionText(m.condition), m.observable);
    const auto [it, fresh] = first.emplace(key, &m);
    if (fresh) continue;
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s:%d: observable=%s must be named once per condition over all the conditions "
        "files: %s:%d has %s.%s at condition '%s' already",
        m.file, m.line, m.observable, it->second->file, it->second->line, m.scenario, m.observable,
        dem::scenario::ConditionText(m.condition)));
  }
  return out;
}

}  // namespace crosscut
