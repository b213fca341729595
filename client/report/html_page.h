#pragma once
// One self-contained HTML page: inline CSS, inline SVG figures, HTML tables, a provenance
// block; nothing fetched when it is viewed, and it prints cleanly.
#include <string>
#include <utility>
#include <vector>

#include "client/table.h"

namespace crosscut::report {

class HtmlPage {
 public:
  explicit HtmlPage(std::string title) : title_(std::move(title)) {}
  void Heading(const std::string& text);    // a section: <h2>
  void Paragraph(const std::string& text);  // escaped text
  void Figure(const std::string& figure_html) { body_ += figure_html + "\n"; }
  // Where the figures came from: model version, scale, seeds, kernel, commit, wall time.
  void Provenance(const std::vector<std::pair<std::string, std::string>>& items);
  void TableOf(const Table& table, const std::string& caption);
  std::string Html() const;

 private:
  std::string title_, body_;
};

}  // namespace crosscut::report
