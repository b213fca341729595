#pragma once
// The --format option every table-printing command takes.
#include <map>
#include <string>

#include "CLI/CLI.hpp"
#include "client/table.h"

namespace crosscut {

inline void AddFormatOption(CLI::App* app, Format* format) {
  static const std::map<std::string, Format> kFormats = {
      {"table", Format::kTable}, {"csv", Format::kCsv}, {"json", Format::kJson}};
  app->add_option("--format", *format, "output format: table, csv or json")
      ->transform(CLI::CheckedTransformer(kFormats, CLI::ignore_case))
      ->default_str("table");
}

}  // namespace crosscut
