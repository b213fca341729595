#include "client/report/html_page.h"

#include <variant>

#include "client/report/svg_plot.h"
#include "fmt/format.h"

namespace crosscut::report {
namespace {

constexpr const char* kStyle = R"(
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 2em auto; max-width: 980px; color: #222; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; margin-top: 2em; border-bottom: 1px solid #ccc; }
figure { margin: 1.2em 0; page-break-inside: avoid; }
figcaption { font-size: 0.9em; color: #444; max-width: 720px; }
svg text { font-family: "DejaVu Sans", Arial, sans-serif; }
svg .tick { font-size: 11px; fill: #333; }
svg .axis-label { font-size: 13px; fill: #222; }
svg .legend { font-size: 12px; fill: #222; }
svg .band-label { font-size: 11px; fill: #00664a; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.6em 0 1.4em; page-break-inside: avoid; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
th { background: #f2f2f2; }
td:first-child, th:first-child, td.text { text-align: left; }
caption { caption-side: top; text-align: left; font-weight: bold; padding-bottom: 4px; }
dl.provenance { display: grid; grid-template-columns: max-content auto; gap: 2px 12px; font-size: 0.9em; }
dl.provenance dt { font-weight: bold; }
dl.provenance dd { margin: 0; font-family: "DejaVu Sans Mono", monospace; word-break: break-all; }
@media print { body { margin: 0; max-width: none; } h2 { page-break-after: avoid; } }
)";

std::string CellText(const Cell& c) {
  if (const auto* s = std::get_if<std::string>(&c)) return *s;
  if (const auto* d = std::get_if<double>(&c)) return std::isfinite(*d) ? FormatNumber(*d, 4) : "-";
  if (const auto* i = std::get_if<int64_t>(&c)) return std::to_string(*i);
  return std::get<bool>(c) ? "yes" : "no";
}

}  // namespace

void HtmlPage::Heading(const std::string& text) { body_ += "<h2>" + EscapeXml(text) + "</h2>\n"; }

void HtmlPage::Paragraph(const std::string& text) { body_ += "<p>" + EscapeXml(text) + "</p>\n"; }

void HtmlPage::Provenance(const std::vector<std::pair<std::string, std::string>>& items) {
  body_ += "<dl class=\"provenance\" id=\"provenance\">";
  for (const auto& [name, value] : items)
    body_ += "<dt>" + EscapeXml(name) + "</dt><dd>" + EscapeXml(value) + "</dd>";
  body_ += "</dl>\n";
}

void HtmlPage::TableOf(const Table& table, const std::string& caption) {
  std::string html = "<table><caption>" + EscapeXml(caption) + "</caption><tr>";
  for (const std::string& c : table.columns) html += "<th>" + EscapeXml(c) + "</th>";
  html += "</tr>";
  for (const std::vector<Cell>& row : table.rows) {
    html += "<tr>";
    for (const Cell& c : row) {
      html += std::holds_alternative<std::string>(c) ? "<td class=\"text\">" : "<td>";
      html += EscapeXml(CellText(c)) + "</td>";
    }
    html += "</tr>";
  }
  body_ += html + "</table>\n";
}

std::string HtmlPage::Html() const {
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{0}</title>"
      "<style>{1}</style></head>\n<body>\n<h1>{0}</h1>\n{2}</body></html>\n",
      EscapeXml(title_), kStyle, body_);
}

}  // namespace crosscut::report
