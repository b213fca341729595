#include "server/convert_loop.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"

namespace crosscut {
namespace {

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

std::optional<double> Finite(double v) {
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

bool IsPlainName(const std::string& name) {
  return !name.empty() && name.size() <= 100 &&
         name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") ==
             std::string::npos;
}

v1::Measurement ToMeasurementProto(const dem::scenario::Measurement& m) {
  v1::Measurement out;
  out.set_line(m.line);
  out.set_scenario(m.scenario);
  for (const auto& [name, v] : m.condition) (*out.mutable_condition())[name] = v;
  out.set_observable(m.observable);
  out.set_value(m.value);
  out.set_sd(m.sd);
  out.set_repeats(m.repeats);
  out.set_unit(m.unit);
  out.set_source(m.source);
  return out;
}

dem::scenario::Measurement FromMeasurementProto(const v1::Measurement& m) {
  dem::scenario::Measurement out;
  out.line = m.line();
  out.scenario = m.scenario();
  out.condition.insert(m.condition().begin(), m.condition().end());
  out.observable = m.observable();
  out.value = m.value();
  out.sd = m.sd();
  out.repeats = m.repeats();
  out.unit = m.unit();
  out.source = m.source();
  return out;
}

absl::StatusOr<db::MeasurementSet> ToMeasurementSetRow(const v1::MeasurementSet& set) {
  if (!IsPlainName(set.name())) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "measurements: --name=%s must be 1 to 100 letters, digits, '_', '.' or '-'", set.name()));
  }
  if (set.rows().empty()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "measurements: %s has no rows: a set must hold at least one measured value",
        set.source_file().empty() ? "the set" : set.source_file()));
  }
  db::MeasurementSet out;
  out.name = set.name();
  out.source_file = set.source_file().empty() ? "measurements" : set.source_file();
  const dem::scenario::Ore ore = dem::scenario::PaperOre();
  for (int k = 0; k < set.rows_size(); ++k) {
    const dem::scenario::Measurement m = FromMeasurementProto(set.rows(k));
    if (absl::Status s = dem::scenario::CheckMeasurement(m, ore); !s.ok()) {
      const std::string where = m.line > 0 ? absl::StrFormat("%s:%d", out.source_file, m.line)
                                           : absl::StrFormat("measurements[%d]", k);
      return absl::InvalidArgumentError(absl::StrFormat("%s: %s", where, s.message()));
    }
    out.rows.push_back({m.line > 0 ? m.line : k + 1, m.scenario,
                        dem::scenario::ConditionText(m.condition), m.observable, m.value, m.sd,
                        m.repeats, m.unit, m.source});
  }
  return out;
}

void ToMeasurementSetProto(const db::MeasurementSet& set, bool with_rows, v1::MeasurementSet* out) {
  out->set_name(set.name);
  out->set_source_file(set.source_file);
  out->set_imported_at(set.imported_at);
  out->set_row_count(static_cast<int64_t>(set.rows.size()));
  if (!with_rows) return;
  for (const db::MeasurementRow& r : set.rows) {
    dem::scenario::Measurement m;
    m.line = r.line;
    m.scenario = r.scenario;
    // Stored canonical, so it parses.
    m.condition = dem::scenario::ParseCondition(r.condition).value_or(dem::scenario::Condition{});
    m.observable = r.observable;
    m.value = r.value;
    m.sd = r.sd;
    m.repeats = r.repeats;
    m.unit = r.unit;
    m.source = r.source;
    *out->add_rows() = ToMeasurementProto(m);
  }
}

void ToModelVersionProto(const db::ModelVersion& version, v1::ModelVersion* out) {
  out->set_name(version.name);
  out->set_spec(version.spec);
  if (version.parent) out->set_parent(*version.parent);
  out->set_note(version.note);
  out->set_created_at(version.created_at);
}

absl::StatusOr<db::Comparison> ToComparisonRow(const v1::Comparison& c) {
  if (c.model().empty() || c.measurement_set().empty() || c.scale().empty()) {
    return absl::InvalidArgumentError(
        "comparison: model, measurement_set and scale must be given");
  }
  if (!std::isfinite(c.chi2()) || c.chi2() < 0 || c.dof() < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "comparison: chi2=%g must be finite and >= 0 and dof=%d >= 0", c.chi2(), c.dof()));
  }
  db::Comparison out;
  out.model = c.model();
  out.measurement_set = c.measurement_set();
  out.scale = c.scale();
  out.kernel_version = c.kernel_version();
  out.replicates = c.replicates();
  if (c.sweep_id() > 0) out.sweep_id = c.sweep_id();
  out.chi2 = c.chi2();
  out.dof = c.dof();
  if (c.replicates() < 1 || c.dof() > c.rows_size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "comparison: replicates=%d must be >= 1 and dof=%d at most the %d rows", c.replicates(),
        c.dof(), c.rows_size()));
  }
  for (int k = 0; k < c.rows_size(); ++k) {
    const v1::ComparisonRow& r = c.rows(k);
    if (!std::isfinite(r.measured()) || !(r.sd() > 0) || !std::isfinite(r.sd()) ||
        r.repeats() < 1 || !(r.u() > 0) || !std::isfinite(r.u()) || r.n() < 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "comparison: rows[%d]: measured=%g, sd=%g, u=%g must be finite (sd, u > 0), "
          "repeats=%d >= 1 and n=%d >= 0",
          k, r.measured(), r.sd(), r.u(), r.repeats(), r.n()));
    }
    out.rows.push_back({r.scenario(), r.condition(), r.observable(), r.measured(), r.sd(),
                        r.repeats(), r.u(), Finite(r.predicted()), Finite(r.se()),
                        Finite(r.z()), r.n()});
  }
  return out;
}

void ToComparisonProto(const db::Comparison& c, v1::Comparison* out) {
  out->set_id(c.id);
  out->set_model(c.model);
  out->set_measurement_set(c.measurement_set);
  out->set_scale(c.scale);
  out->set_kernel_version(c.kernel_version);
  out->set_replicates(c.replicates);
  out->set_sweep_id(c.sweep_id.value_or(0));
  out->set_chi2(c.chi2);
  out->set_dof(c.dof);
  out->set_created_at(c.created_at);
  for (const db::ComparisonRow& r : c.rows) {
    v1::ComparisonRow* row = out->add_rows();
    row->set_scenario(r.scenario);
    row->set_condition(r.condition);
    row->set_observable(r.observable);
    row->set_measured(r.measured);
    row->set_sd(r.sd);
    row->set_repeats(r.repeats);
    row->set_u(r.u);
    row->set_predicted(r.predicted.value_or(kNone));
    row->set_se(r.se.value_or(kNone));
    row->set_n(r.n);
    row->set_z(r.z.value_or(kNone));
  }
}

void ToComparisonProto(const db::ComparisonSummary& s, v1::Comparison* out) {
  out->set_id(s.id);
  out->set_model(s.model);
  if (s.parent) out->set_parent(*s.parent);
  out->set_model_created_at(s.model_created_at);
  out->set_measurement_set(s.measurement_set);
  out->set_scale(s.scale);
  out->set_kernel_version(s.kernel_version);
  out->set_chi2(s.chi2);
  out->set_dof(s.dof);
  out->set_created_at(s.created_at);
}

}  // namespace crosscut
