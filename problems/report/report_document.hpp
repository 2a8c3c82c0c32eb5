#pragma once
// A small document model for the reports the command line writes (`grains compare`,
// `grains validate`): headings, paragraphs, preformatted text, tables and images, rendered
// once to Markdown and once to a self-contained HTML page (images embedded as base64 data URIs,
// a short inline style sheet, nothing fetched), so that the two files say the same thing.
//
// Text is plain: the HTML renderer escapes &, <, >, " and ' (core/xml_text.hpp); the Markdown
// renderer escapes the table separator | in cells. Images are PNG files read when rendering:
// Markdown links to them by their file name (the report sits beside them), HTML embeds their bytes.
#include <filesystem>
#include <string>
#include <vector>

namespace grains {

struct ReportBlock {
    enum class Kind { heading, paragraph, preformatted, table, image };
    Kind kind = Kind::paragraph;
    int level = 1;                              // heading
    std::string text;                           // heading, paragraph, preformatted; image caption
    std::vector<std::string> header;            // table
    std::vector<std::vector<std::string>> rows; // table
    std::filesystem::path image;                // image: a PNG file
};

class ReportDocument {
  public:
    void heading(int level, std::string text);
    void paragraph(std::string text);
    void preformatted(std::string text);
    void table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows);
    void image(std::filesystem::path png, std::string caption);
    void append(const ReportDocument& other);

    const std::vector<ReportBlock>& blocks() const { return blocks_; }

    std::string markdown() const;
    // `title` goes in <title>; images that cannot be read are replaced by a note.
    std::string html(const std::string& title) const;

  private:
    std::vector<ReportBlock> blocks_;
};

// RFC 4648 base64 of a byte string.
std::string base64(const std::string& bytes);

} // namespace grains
