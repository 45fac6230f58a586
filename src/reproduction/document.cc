#include "platoon/reproduction/document.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "platoon/reproduction/base64.h"

namespace platoon::reproduction {

Span Text(std::string text) { return {Span::Kind::kText, std::move(text), {}}; }
Span Strong(std::string text) { return {Span::Kind::kStrong, std::move(text), {}}; }
Span Code(std::string text) { return {Span::Kind::kCode, std::move(text), {}}; }
Span Link(std::string text, std::string target) {
  return {Span::Kind::kLink, std::move(text), std::move(target)};
}
Span Mark(CheckStatus status) { return {Span::Kind::kMark, {}, {}, status}; }

std::string Slug(std::string_view title) {
  std::string out;
  for (const char c : title) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80 || std::isalnum(u) || c == '-' || c == '_') {
      out += u < 0x80 ? static_cast<char>(std::tolower(u)) : c;
    } else if (c == ' ') {
      out += '-';
    }
  }
  return out;
}

Section MakeSection(std::string title, std::string css_class) {
  Section s;
  s.id = Slug(title);
  s.title = std::move(title);
  s.css_class = std::move(css_class);
  return s;
}

std::string EscapeHtml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string EscapeMarkdown(std::string_view text) {
  // Emphasis, code, links, raw HTML, table cells, strikethrough, math (on forges that render
  // it) and entity references; the block-level markers are handled at the start of a block.
  static constexpr std::string_view kSpecial = "\\`*_[]<>|~$&";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '\n') {
      out += ' ';
      continue;
    }
    if (kSpecial.find(c) != std::string_view::npos) out += '\\';
    out += c;
  }
  return out;
}

namespace {

constexpr std::string_view kMarkText[] = {"✔ pass", "✗ FAIL", "– not checked"};
constexpr std::string_view kMarkClass[] = {"pass", "fail", "skip"};

std::string_view MarkText(CheckStatus s) { return kMarkText[static_cast<int>(s)]; }
std::string_view MarkClass(CheckStatus s) { return kMarkClass[static_cast<int>(s)]; }

// ---- Markdown ----

std::string MarkdownCode(std::string text, bool in_table) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::size_t longest = 0, run = 0;
  for (const char c : text) {
    run = c == '`' ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  const std::string fence(longest + 1, '`');
  const bool pad = !text.empty() && (text.front() == '`' || text.back() == '`');
  if (in_table) {
    std::string escaped;
    for (const char c : text) escaped += c == '|' ? std::string("\\|") : std::string(1, c);
    text = std::move(escaped);
  }
  return fence + (pad ? " " : "") + text + (pad ? " " : "") + fence;
}

std::string MarkdownInlines(const Inlines& spans, bool in_table = false) {
  std::string out;
  for (const Span& s : spans) {
    switch (s.kind) {
      case Span::Kind::kText:
        out += EscapeMarkdown(s.text);
        break;
      case Span::Kind::kStrong: {
        // Delimiters next to white space would not close (CommonMark's flanking rule).
        const std::size_t first = s.text.find_first_not_of(' ');
        if (first == std::string::npos) {
          out += s.text;
          break;
        }
        const std::size_t last = s.text.find_last_not_of(' ');
        out += s.text.substr(0, first) + "**" +
               EscapeMarkdown(s.text.substr(first, last - first + 1)) + "**" +
               s.text.substr(last + 1);
        break;
      }
      case Span::Kind::kCode:
        out += MarkdownCode(s.text, in_table);
        break;
      case Span::Kind::kLink:
        out += "[" + EscapeMarkdown(s.text) + "](" + s.target + ")";
        break;
      case Span::Kind::kMark:
        out += s.status == CheckStatus::kFail ? "**" + std::string(MarkText(s.status)) + "**"
                                              : std::string(MarkText(s.status));
        break;
    }
  }
  return out;
}

// A paragraph must not open a block by accident: a heading, list, quote or thematic break.
std::string MarkdownBlockText(const std::string& text) {
  std::size_t split = 0;  // 1 + the index of the character that would open a block; 0: none
  const std::size_t digits = text.find_first_not_of("0123456789");
  if (!text.empty() && std::string_view("#+-=").find(text.front()) != std::string_view::npos) {
    split = 1;
  } else if (digits > 0 && digits != std::string::npos &&
             (text[digits] == '.' || text[digits] == ')')) {
    split = digits + 1;
  }
  if (split == 0) return text;
  std::string out(text, 0, split - 1);
  out += '\\';
  out.append(text, split - 1, std::string::npos);
  return out;
}

std::string MarkdownTable(const Table& t) {
  const auto align = [&](std::size_t c) { return c < t.align.size() ? t.align[c] : Align::kLeft; };
  std::string out = "|";
  for (const std::string& h : t.header) {
    out += ' ';
    out += EscapeMarkdown(h);
    out += " |";
  }
  out += "\n|";
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    out += align(c) == Align::kRight ? "---:|" : "---|";
  }
  out += '\n';
  for (const auto& row : t.rows) {
    out += '|';
    for (const Inlines& cell : row) {
      out += ' ';
      out += MarkdownInlines(cell, true);
      out += " |";
    }
    out += '\n';
  }
  out += '\n';
  return out;
}

std::string MarkdownBlock(const Block& b) {
  switch (b.kind) {
    case Block::Kind::kParagraph:
    case Block::Kind::kSummary:
      return MarkdownBlockText(MarkdownInlines(b.text)) + "\n\n";
    case Block::Kind::kTable:
      return MarkdownTable(b.table);
    case Block::Kind::kImage:
      return "![" + EscapeMarkdown(b.image_alt) + "](" + b.image_path + ")\n\n";
    case Block::Kind::kList: {
      std::string out;
      for (const Inlines& item : b.items) out += "- " + MarkdownInlines(item) + "\n";
      return out + "\n";
    }
  }
  return {};
}

void MarkdownSection(const Section& s, int level, std::string& out) {
  if (s.separated) out += "---\n\n";
  out += std::string(static_cast<std::size_t>(level), '#') + " " + EscapeMarkdown(s.title) + "\n\n";
  for (const Block& b : s.blocks) out += MarkdownBlock(b);
  for (const Section& sub : s.sections) MarkdownSection(sub, level + 1, out);
}

// ---- HTML ----

constexpr std::string_view kStyle = R"(
:root { color-scheme: light; }
body { margin: 0; background: #fff; color: #1b1b1b; line-height: 1.5;
  font-family: system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; }
main { max-width: 64rem; margin: 0 auto; padding: 1rem 1.25rem 3rem; }
h1 { font-size: 1.7rem; line-height: 1.25; }
h2 { border-bottom: 1px solid #ddd; padding-bottom: 0.2rem; margin-top: 2rem; }
a { color: #0b57d0; }
code { font-family: ui-monospace, "DejaVu Sans Mono", monospace; font-size: 0.9em;
  background: #f3f3f3; padding: 0 0.2em; border-radius: 3px; }
img { max-width: 100%; height: auto; display: block; }
figure.plot { margin: 1rem 0; }
.table-wrap { overflow-x: auto; margin: 0.5rem 0 1rem; -webkit-overflow-scrolling: touch; }
table { border-collapse: collapse; font-size: 0.92rem; }
th, td { border: 1px solid #c8c8c8; padding: 0.25rem 0.5rem; text-align: left;
  vertical-align: top; }
thead th { background: #f2f2f2; }
th.num, td.num { text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }
.mark { white-space: nowrap; font-weight: 600; }
.mark.pass { color: #0a6b2d; }
.mark.fail { color: #b00020; }
.mark.skip { color: #5f5f5f; }
.summary { font-size: 1.15rem; font-weight: 600; padding: 0.5rem 0.75rem;
  border-left: 6px solid; }
.summary.pass { color: #0a6b2d; background: #eef8f1; }
.summary.fail { color: #b00020; background: #fdecee; }
.lead { font-size: 1.1rem; margin-top: -0.4rem; }
.caption { border-left: 3px solid #ccc; padding-left: 0.75rem; color: #333; }
.note { color: #555; }
nav.contents ul { padding-left: 1.25rem; margin: 0.25rem 0; }
hr.separator { border: 0; border-top: 4px double #888; margin: 3rem 0 1rem; }
section.beyond > h2 { border-bottom-style: dashed; }
@media (max-width: 40rem) {
  main { padding: 0.5rem 0.6rem 2rem; }
  h1 { font-size: 1.35rem; }
  table { font-size: 0.82rem; }
}
@media print {
  main { max-width: none; padding: 0; }
  a { color: inherit; text-decoration: none; }
  nav.contents { break-after: page; }
  section.figure { break-before: page; }
  .table-wrap { overflow: visible; }
  figure.plot, tr { break-inside: avoid; }
  .summary { background: none; }
}
)";

// Records into the page whether each figure decoded (naturalWidth > 0) and whether the page
// fits the width of the screen, for tools that inspect the DOM.
constexpr std::string_view kScript = R"(
window.addEventListener('load', function () {
  for (const img of document.images) img.dataset.naturalWidth = String(img.naturalWidth);
  const body = document.body;
  body.dataset.scrollWidth = String(document.documentElement.scrollWidth);
  body.dataset.viewportWidth = String(window.innerWidth);
  body.dataset.imagesChecked = 'true';
});
)";

std::string HtmlInlines(const Inlines& spans) {
  std::string out;
  for (const Span& s : spans) {
    switch (s.kind) {
      case Span::Kind::kText:
        out += EscapeHtml(s.text);
        break;
      case Span::Kind::kStrong:
        out += "<strong>" + EscapeHtml(s.text) + "</strong>";
        break;
      case Span::Kind::kCode:
        out += "<code>" + EscapeHtml(s.text) + "</code>";
        break;
      case Span::Kind::kLink:
        out += "<a href=\"" + EscapeHtml(s.target) + "\">" + EscapeHtml(s.text) + "</a>";
        break;
      case Span::Kind::kMark:
        out += fmt::format("<span class=\"mark {}\">{}</span>", MarkClass(s.status),
                           MarkText(s.status));
        break;
    }
  }
  return out;
}

std::string HtmlTable(const Table& t) {
  const auto cls = [&](std::size_t c) {
    return c < t.align.size() && t.align[c] == Align::kRight ? " class=\"num\"" : "";
  };
  std::string out = "<div class=\"table-wrap\"><table";
  if (!t.id.empty()) out += " id=\"" + EscapeHtml(t.id) + "\"";
  out += ">\n<thead><tr>";
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    out += fmt::format("<th scope=\"col\"{}>{}</th>", cls(c), EscapeHtml(t.header[c]));
  }
  out += "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    out += "<tr>";
    for (std::size_t c = 0; c < row.size(); ++c) {
      out += fmt::format("<td{}>{}</td>", cls(c), HtmlInlines(row[c]));
    }
    out += "</tr>\n";
  }
  return out + "</tbody>\n</table></div>\n";
}

std::string DataUri(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the report image " + file.string());
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string mime = file.extension() == ".svg" ? "image/svg+xml" : "image/png";
  return "data:" + mime + ";base64," + Base64Encode(bytes);
}

std::string HtmlBlock(const Block& b, const std::filesystem::path& image_dir) {
  switch (b.kind) {
    case Block::Kind::kParagraph:
      return (b.css_class.empty() ? "<p>" : "<p class=\"" + EscapeHtml(b.css_class) + "\">") +
             HtmlInlines(b.text) + "</p>\n";
    case Block::Kind::kSummary:
      return fmt::format("<p id=\"summary\" class=\"summary {}\">{}</p>\n",
                         b.status == CheckStatus::kFail ? "fail" : "pass", HtmlInlines(b.text));
    case Block::Kind::kTable:
      return HtmlTable(b.table);
    case Block::Kind::kImage:
      return "<figure class=\"plot\"><img src=\"" + DataUri(image_dir / b.image_path) +
             "\" alt=\"" + EscapeHtml(b.image_alt) + "\"></figure>\n";
    case Block::Kind::kList: {
      std::string out = "<ul>\n";
      for (const Inlines& item : b.items) out += "<li>" + HtmlInlines(item) + "</li>\n";
      return out + "</ul>\n";
    }
  }
  return {};
}

void HtmlSection(const Section& s, int level, const std::filesystem::path& image_dir,
                 std::string& out) {
  if (s.separated) out += "<hr class=\"separator\">\n";
  out += "<section id=\"" + EscapeHtml(s.id) + "\"";
  if (!s.css_class.empty()) out += " class=\"" + EscapeHtml(s.css_class) + "\"";
  out += fmt::format(">\n<h{0}>{1}</h{0}>\n", level, EscapeHtml(s.title));
  for (const Block& b : s.blocks) out += HtmlBlock(b, image_dir);
  for (const Section& sub : s.sections) HtmlSection(sub, level + 1, image_dir, out);
  out += "</section>\n";
}

}  // namespace

std::string RenderMarkdown(const Document& doc) {
  std::string out = "# " + EscapeMarkdown(doc.title) + "\n\n";
  for (const Block& b : doc.preamble) out += MarkdownBlock(b);
  out += "## Contents\n\n";
  for (const Section& s : doc.sections) {
    out += "- [" + EscapeMarkdown(s.title) + "](#" + s.id + ")\n";
    for (const Section& sub : s.sections) {
      out += "  - [" + EscapeMarkdown(sub.title) + "](#" + sub.id + ")\n";
    }
  }
  out += "\n";
  for (const Section& s : doc.sections) MarkdownSection(s, 2, out);
  while (out.size() > 1 && out[out.size() - 1] == '\n' && out[out.size() - 2] == '\n') {
    out.pop_back();
  }
  return out;
}

std::string RenderHtml(const Document& doc, const std::filesystem::path& image_dir) {
  std::string out = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  out += "<title>" + EscapeHtml(doc.title) + "</title>\n<style>" + std::string(kStyle) +
         "</style>\n</head>\n<body>\n<main>\n";
  out += "<h1>" + EscapeHtml(doc.title) + "</h1>\n";
  for (const Block& b : doc.preamble) out += HtmlBlock(b, image_dir);
  out +=
      "<nav class=\"contents\" aria-labelledby=\"contents\">\n<h2 "
      "id=\"contents\">Contents</h2>\n<ul>\n";
  for (const Section& s : doc.sections) {
    out += "<li><a href=\"#" + EscapeHtml(s.id) + "\">" + EscapeHtml(s.title) + "</a>";
    if (!s.sections.empty()) {
      out += "\n<ul>\n";
      for (const Section& sub : s.sections) {
        out +=
            "<li><a href=\"#" + EscapeHtml(sub.id) + "\">" + EscapeHtml(sub.title) + "</a></li>\n";
      }
      out += "</ul>\n";
    }
    out += "</li>\n";
  }
  out += "</ul>\n</nav>\n";
  for (const Section& s : doc.sections) HtmlSection(s, 2, image_dir, out);
  out += "</main>\n<script>" + std::string(kScript) + "</script>\n</body>\n</html>\n";
  return out;
}

}  // namespace platoon::reproduction
