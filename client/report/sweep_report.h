#pragma once
// The HTML report of one sweep (docs/report.md), from what the service serves about it:
// its status, its tables and its jobs. Pure: protos in, a page out, so the figures are
// tested without a server.
#include <string>

#include "crosscut.pb.h"

namespace crosscut::report {

struct SweepData {
  v1::SweepStatus status;
  v1::ExtractionTable extraction;  // cutter sweeps
  v1::BiasTable bias;
  v1::DelimitationTable delimitation;
  v1::JobList jobs;
  std::string generated_at;  // when the report was written (UTC, ISO 8601)
};

// A cutter sweep: extraction (paper Eq. 1) against each swept parameter, one line per size
// group, as the paper's Figures 6 to 14, with Gy's rules shaded; the grade bias with its
// 95 % CI; delimitation; the tables.
std::string CutterSweepHtml(const SweepData& sweep);

// Any other sweep (the lab tests, the sphere tests): each observable against each swept
// parameter, mean +/- SE over the replicates; the table.
std::string ObservablesSweepHtml(const SweepData& sweep);

}  // namespace crosscut::report
