#include "server/loop_service.h"

#include "absl/strings/str_format.h"
#include "dem/model_spec.h"
#include "dem/scenarios/ore.h"
#include "server/convert_loop.h"
#include "server/guarded.h"
#include "spdlog/spdlog.h"

namespace crosscut {
namespace {

class LoopService final : public v1::Loop::Service {
 public:
  LoopService(db::ResultsDb& db, std::string token) : db_(db), token_(std::move(token)) {}

  grpc::Status ImportMeasurements(grpc::ServerContext* context, const v1::MeasurementSet* request,
                                  v1::MeasurementSet* response) override {
    return Guarded(context, token_, [&]() -> grpc::Status {
      absl::StatusOr<db::MeasurementSet> set = ToMeasurementSetRow(*request);
      if (!set.ok()) return ToGrpc(set.status());
      if (absl::Status s = db_.ImportMeasurements(*set); !s.ok()) return ToGrpc(s);
      spdlog::info("server: measurement set '{}' imported: {} rows from {}", set->name,
                   set->rows.size(), set->source_file);
      return Answer(db_.GetMeasurementSet(set->name), false, response);
    });
  }

  grpc::Status ListMeasurementSets(grpc::ServerContext* context,
                                   const v1::ListMeasurementSetsRequest*,
                                   v1::MeasurementSetList* response) override {
    return Guarded(context, token_, [&]() -> grpc::Status {
      absl::StatusOr<std::vector<db::MeasurementSet>> sets = db_.ListMeasurementSets();
      if (!sets.ok()) return ToGrpc(sets.status());
      for (const db::MeasurementSet& head : *sets) {
        // The count comes with the rows; sets are small (tens to hundreds of rows).
        absl::StatusOr<db::MeasurementSet> full = db_.GetMeasurementSet(head.name);
        if (!full.ok()) return ToGrpc(full.status());
        ToMeasurementSetProto(*full, false, response->add_sets());
      }
      return grpc::Status::OK;
    });
  }

  grpc::Status GetMeasurementSet(grpc::ServerContext* context, const v1::MeasurementSetRef* request,
                                 v1::MeasurementSet* response) override {
    return Guarded(context, token_, [&]() -> grpc::Status {
      return Answer(db_.GetMeasurementSet(request->name()), true, response);
    });
  }

  grpc::Status SaveModelVersion(grpc::ServerContext* context, const v1::ModelVersion* request,
                                v1::ModelVersion* response) override {
    return Guarded(context, token_, [&]() -> grpc::Status {
      if (!IsPlainName(request->name())) {
        return ToGrpc(absl::InvalidArgumentError(absl::StrFormat(
            "model save: NAME=%s must be 1 to 100 letters, digits, '_', '.' or '-'",
            request->name())));
      }
      absl::StatusOr<dem::ModelSpec> spec = dem::scenario::ParseModelOrName(request->spec());
      if (!spec.ok()) {
        return ToGrpc(absl::InvalidArgumentError("model save: " + std::string(spec.status().message())));
      }
      db::ModelVersion version{request->name(), dem::WithEveryParameter(*spec).ToString(),
                               std::nullopt, request->note(), ""};
      if (request->has_parent()) version.parent = request->parent();
      if (absl::Status s = db_.SaveModelVersion(version); !s.ok()) return ToGrpc(s);
      absl::StatusOr<db::ModelVersion> saved = db_.GetModelVersion(version.name);
      if (!saved.ok()) return ToGrpc(saved.status());
      ToModelVersionProto(*saved, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status ListModelVersions(grpc::ServerContext* context, const v1::ListModelVersionsRequest*,
                                 v1::ModelVersionList* response) override {
    return Guarded(context, token_, [&]() -> grpc::Status {
      absl::StatusOr<std::vector<db::ModelVersion>> all = db_.ListModelVersions();
      if (!all.ok()) return ToGrpc(all.status());
      for (const db::ModelVersion& v : *all) ToModelVersionProto(v, response->add_versions());
      return grpc::Status::OK;
    });
  }

  grpc::Status GetModelVersion(grpc::ServerContext* context, const v1::ModelVersionRef* request,
                               v1::ModelVersion* response) override {
    return Guarded(context, token_, [&]() -> grpc::Status {
      absl::StatusOr<db::ModelVersion> v = db_.GetModelVersion(request->name());
      if (!v.ok()) return ToGrpc(v.status());
      ToModelVersionProto(*v, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status RecordComparison(grpc::ServerContext* context, const v1::Comparison* request,
                                v1::ComparisonRef* response) override {
    return Guarded(context, token_, [&]() -> grpc::Status {
      absl::StatusOr<db::Comparison> row = ToComparisonRow(*request);
      if (!row.ok()) return ToGrpc(row.status());
      absl::StatusOr<int64_t> id = db_.RecordComparison(*row);
      if (!id.ok()) return ToGrpc(id.status());
      response->set_id(*id);
      return grpc::Status::OK;
    });
  }

  grpc::Status GetComparison(grpc::ServerContext* context, const v1::ComparisonRef* request,
                             v1::Comparison* response) override {
    return Guarded(context, token_, [&]() -> grpc::Status {
      absl::StatusOr<db::Comparison> c = db_.GetComparison(request->id());
      if (!c.ok()) return ToGrpc(c.status());
      ToComparisonProto(*c, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status ListComparisons(grpc::ServerContext* context, const v1::ListComparisonsRequest* request,
                               v1::ComparisonList* response) override {
    return Guarded(context, token_, [&]() -> grpc::Status {
      absl::StatusOr<std::vector<db::ComparisonSummary>> all =
          db_.ListComparisons(request->measurement_set());
      if (!all.ok()) return ToGrpc(all.status());
      for (const db::ComparisonSummary& s : *all) ToComparisonProto(s, response->add_comparisons());
      return grpc::Status::OK;
    });
  }

 private:
  static grpc::Status Answer(const absl::StatusOr<db::MeasurementSet>& set, bool with_rows,
                             v1::MeasurementSet* response) {
    if (!set.ok()) return ToGrpc(set.status());
    ToMeasurementSetProto(*set, with_rows, response);
    return grpc::Status::OK;
  }

  db::ResultsDb& db_;
  const std::string token_;
};

}  // namespace

std::unique_ptr<v1::Loop::Service> MakeLoopService(db::ResultsDb& db, std::string token) {
  return std::make_unique<LoopService>(db, std::move(token));
}

absl::Status EnsurePaperModelVersion(db::ResultsDb& db) {
  if (db.GetModelVersion("paper").ok()) return absl::OkStatus();
  absl::StatusOr<dem::ModelSpec> spec = dem::scenario::ParseModelOrName("paper");
  if (!spec.ok()) return spec.status();
  absl::Status s = db.SaveModelVersion(
      {"paper", dem::WithEveryParameter(*spec).ToString(), std::nullopt,
       "the paper's Solution 2 (Table 6): rolling friction 0.69, sliding friction 0.90, "
       "attractive force 0.58",
       ""});
  // Another process may have saved it between the look and the save.
  if (absl::IsAlreadyExists(s)) return absl::OkStatus();
  return s;
}

}  // namespace crosscut
