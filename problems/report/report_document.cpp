#include "problems/report/report_document.hpp"

#include "core/xml_text.hpp"

#include <fstream>
#include <sstream>

namespace grains {

void ReportDocument::heading(int level, std::string text) {
    ReportBlock b;
    b.kind = ReportBlock::Kind::heading;
    b.level = level;
    b.text = std::move(text);
    blocks_.push_back(std::move(b));
}

void ReportDocument::paragraph(std::string text) {
    ReportBlock b;
    b.kind = ReportBlock::Kind::paragraph;
    b.text = std::move(text);
    blocks_.push_back(std::move(b));
}

void ReportDocument::preformatted(std::string text) {
    ReportBlock b;
    b.kind = ReportBlock::Kind::preformatted;
    b.text = std::move(text);
    blocks_.push_back(std::move(b));
}

void ReportDocument::table(std::vector<std::string> header,
                           std::vector<std::vector<std::string>> rows) {
    ReportBlock b;
    b.kind = ReportBlock::Kind::table;
    b.header = std::move(header);
    b.rows = std::move(rows);
    blocks_.push_back(std::move(b));
}

void ReportDocument::image(std::filesystem::path png, std::string caption) {
    ReportBlock b;
    b.kind = ReportBlock::Kind::image;
    b.image = std::move(png);
    b.text = std::move(caption);
    blocks_.push_back(std::move(b));
}

void ReportDocument::append(const ReportDocument& other) {
    blocks_.insert(blocks_.end(), other.blocks_.begin(), other.blocks_.end());
}

namespace {

std::string cell(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '|') {
            out += "\\|";
        } else if (c == '\n') {
            out += ' ';
        } else {
            out += c;
        }
    }
    return out;
}

bool read_bytes(const std::filesystem::path& p, std::string& bytes) {
    std::ifstream in(p, std::ios::binary);
    if (!in) {
        return false;
    }
    std::ostringstream s;
    s << in.rdbuf();
    bytes = s.str();
    return true;
}

} // namespace

std::string ReportDocument::markdown() const {
    std::ostringstream out;
    for (const ReportBlock& b : blocks_) {
        switch (b.kind) {
        case ReportBlock::Kind::heading:
            out << std::string(static_cast<std::size_t>(b.level), '#') << ' ' << b.text << "\n\n";
            break;
        case ReportBlock::Kind::paragraph:
            out << b.text << "\n\n";
            break;
        case ReportBlock::Kind::preformatted:
            out << "```\n" << b.text << (b.text.ends_with('\n') ? "" : "\n") << "```\n\n";
            break;
        case ReportBlock::Kind::table:
            out << '|';
            for (const std::string& h : b.header) {
                out << ' ' << cell(h) << " |";
            }
            out << "\n|";
            for (std::size_t k = 0; k < b.header.size(); ++k) {
                out << (k == 0 ? "---|" : "---:|");
            }
            out << '\n';
            for (const auto& row : b.rows) {
                out << '|';
                for (const std::string& c : row) {
                    out << ' ' << cell(c) << " |";
                }
                out << '\n';
            }
            out << '\n';
            break;
        case ReportBlock::Kind::image:
            out << "![" << b.text << "](" << b.image.filename().string() << ")\n\n";
            break;
        }
    }
    return out.str();
}

std::string ReportDocument::html(const std::string& title) const {
    std::ostringstream out;
    out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
        << xml_escaped(title) << "</title>\n<style>\n"
        << "body{font-family:sans-serif;max-width:70em;margin:1em auto;padding:0 1em}\n"
        << "table{border-collapse:collapse;margin:0.5em 0}\n"
        << "td,th{border:1px solid #bbb;padding:0.2em 0.6em;text-align:right}\n"
        << "td:first-child,th:first-child{text-align:left}\n"
        << "pre{background:#f4f4f4;padding:0.5em;overflow-x:auto}\n"
        << "img{max-width:100%}\n</style>\n</head>\n<body>\n";
    for (const ReportBlock& b : blocks_) {
        switch (b.kind) {
        case ReportBlock::Kind::heading:
            out << "<h" << b.level << '>' << xml_escaped(b.text) << "</h" << b.level << ">\n";
            break;
        case ReportBlock::Kind::paragraph:
            out << "<p>" << xml_escaped(b.text) << "</p>\n";
            break;
        case ReportBlock::Kind::preformatted:
            out << "<pre>" << xml_escaped(b.text) << "</pre>\n";
            break;
        case ReportBlock::Kind::table:
            out << "<table>\n<tr>";
            for (const std::string& h : b.header) {
                out << "<th>" << xml_escaped(h) << "</th>";
            }
            out << "</tr>\n";
            for (const auto& row : b.rows) {
                out << "<tr>";
                for (const std::string& c : row) {
                    out << "<td>" << xml_escaped(c) << "</td>";
                }
                out << "</tr>\n";
            }
            out << "</table>\n";
            break;
        case ReportBlock::Kind::image: {
            std::string bytes;
            if (read_bytes(b.image, bytes)) {
                out << "<figure><img alt=\"" << xml_escaped(b.text)
                    << "\" src=\"data:image/png;base64," << base64(bytes) << "\"><figcaption>"
                    << xml_escaped(b.text) << "</figcaption></figure>\n";
            } else {
                out << "<p>(plot " << xml_escaped(b.image.filename().string())
                    << " not available)</p>\n";
            }
            break;
        }
        }
    }
    out << "</body>\n</html>\n";
    return out.str();
}

std::string base64(const std::string& bytes) {
    static constexpr char alphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t k = 0;
    for (; k + 2 < bytes.size(); k += 3) {
        const unsigned v = (static_cast<unsigned char>(bytes[k]) << 16) |
                           (static_cast<unsigned char>(bytes[k + 1]) << 8) |
                           static_cast<unsigned char>(bytes[k + 2]);
        out += alphabet[(v >> 18) & 63];
        out += alphabet[(v >> 12) & 63];
        out += alphabet[(v >> 6) & 63];
        out += alphabet[v & 63];
    }
    const std::size_t rest = bytes.size() - k;
    if (rest > 0) {
        unsigned v = static_cast<unsigned char>(bytes[k]) << 16;
        if (rest == 2) {
            v |= static_cast<unsigned char>(bytes[k + 1]) << 8;
        }
        out += alphabet[(v >> 18) & 63];
        out += alphabet[(v >> 12) & 63];
        out += rest == 2 ? alphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

} // namespace grains
