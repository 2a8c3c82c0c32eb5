#pragma once
// Text escaped for XML and HTML: & < > " ' as entities, so that file names and report text
// never break the markup (the XDMF sidecar, the HTML reports of the command line).
#include <string>
#include <string_view>

namespace grains {

inline std::string xml_escaped(std::string_view text) {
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
            out += "&apos;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

} // namespace grains
