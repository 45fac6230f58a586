#pragma once
// The report as data (sections, paragraphs, tables, images) and its two renderings: GitHub
// Flavored Markdown (read on a forge or in an editor, images by relative path) and a
// self-contained HTML page (images embedded as data: URIs, no network). Both are written from
// the same Document, so they cannot disagree.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/reproduction/check.h"

namespace platoon::reproduction {

// A run of inline text.
struct Span {
  enum class Kind {
    kText,
    kStrong,
    kCode,
    kLink,  // `text` pointing at `target`: a relative path or "#<section id>"
    kMark,  // the mark of `status`, readable without colour: "✔ pass", "✗ FAIL", "– not checked"
  };
  Kind kind = Kind::kText;
  std::string text;
  std::string target;
  CheckStatus status = CheckStatus::kPass;
};
using Inlines = std::vector<Span>;

Span Text(std::string text);
Span Strong(std::string text);
Span Code(std::string text);
Span Link(std::string text, std::string target);
Span Mark(CheckStatus status);

enum class Align { kLeft, kRight };

struct Table {
  std::string id;                   // HTML id of the table (may be empty)
  std::vector<std::string> header;  // plain text
  std::vector<Align> align;         // per column; missing entries are kLeft
  std::vector<std::vector<Inlines>> rows;
};

struct Block {
  enum class Kind {
    kParagraph,
    kSummary,  // the report's verdict: `status` kFail draws it in red (with the ✗ in the text)
    kTable,
    kImage,  // `image_path` relative to the report, `image_alt`
    kList,
  };
  Kind kind = Kind::kParagraph;
  Inlines text;  // kParagraph, kSummary
  CheckStatus status = CheckStatus::kPass;
  std::string css_class;  // kParagraph: a role for the HTML style ("caption", "note")
  Table table;
  std::string image_path, image_alt;
  std::vector<Inlines> items;  // kList
};

struct Section {
  std::string title;       // plain text
  std::string id;          // the anchor; Slug(title) unless set otherwise
  std::string css_class;   // "figure": printed on a page of its own
  bool separated = false;  // set apart from what precedes it by a rule
  std::vector<Block> blocks;
  std::vector<Section> sections;  // one level down
};

struct Document {
  std::string title;
  std::vector<Block> preamble;  // under the title, above the table of contents
  std::vector<Section> sections;
};

// GitHub's anchor for a heading: lower case, spaces to '-', punctuation other than '-' and '_'
// dropped. ASCII titles give the same anchor on a forge as in the HTML page.
std::string Slug(std::string_view title);

// A section titled `title` with the anchor Slug(title).
Section MakeSection(std::string title, std::string css_class = {});

std::string RenderMarkdown(const Document& doc);

// Images are read from `image_dir` and embedded as data: URIs (PNG). Throws
// std::runtime_error naming an image that cannot be read.
std::string RenderHtml(const Document& doc, const std::filesystem::path& image_dir);

// Text with the characters that HTML gives a meaning (& < > " ') written as references.
std::string EscapeHtml(std::string_view text);
// Text with every character that Markdown (GFM) could read as markup backslash-escaped.
std::string EscapeMarkdown(std::string_view text);

}  // namespace platoon::reproduction
