#include "core/scene_limits.hpp"

#include "core/errors.hpp"

#include <string>
#include <vector>

namespace grains {

namespace {

// A scan of TOML's lexical structure, just enough to know how deep each key lands: strings and
// comments are skipped, dots are counted in keys only (a dot in a value is a number's), and
// brackets and braces in values open levels. Positions are counted as toml++ counts them:
// lines from 1, columns in code points from 1.
class NestingScan {
  public:
    NestingScan(std::string_view text, std::string_view path) : text_(text), path_(path) {}

    void run() {
        while (i_ < text_.size()) {
            const char c = text_[i_];
            if (c == '\n') {
                newline();
            } else if (c == '#') {
                skip_comment();
                continue;
            } else if (c == '"' || c == '\'') {
                skip_string(c);
                line_start_ = false;
                continue;
            } else if (c == ' ' || c == '\t' || c == '\r') {
                // white space keeps the line's start
            } else if (line_start_ && levels_.empty() && c == '[') {
                line_start_ = false;
                header_ = true;
                header_dots_ = 0;
            } else {
                line_start_ = false;
                token(c);
            }
            advance();
        }
    }

  private:
    struct Level {
        char open;    // '[' or '{'
        int dots = 0; // in the key being written, for an inline table
    };

    void token(char c) {
        if (header_) {
            if (c == '.') {
                ++header_dots_;
                check(header_dots_ + 1);
            } else if (c == ']') {
                header_ = false;
                header_depth_ = header_dots_ + 1;
            }
            return;
        }
        if (in_key_) {
            if (c == '.') {
                ++(levels_.empty() ? top_dots_ : levels_.back().dots);
                check(depth() + 1); // the key's parts are its dots and one

            } else if (c == '=') {
                in_key_ = false;
            } else if (c == '}' && !levels_.empty()) {
                levels_.pop_back(); // an empty inline table {}
                in_key_ = false;
            }
            return;
        }
        if (c == '[' || c == '{') {
            levels_.push_back({c});
            check(depth());
            in_key_ = c == '{';
        } else if ((c == ']' || c == '}') && !levels_.empty()) {
            levels_.pop_back();
        } else if (c == ',' && !levels_.empty() && levels_.back().open == '{') {
            levels_.back().dots = 0;
            in_key_ = true;
        }
    }

    // Tables a key at this point lands in: the section's header, the dotted key of the line,
    // then each open array or inline table with the dotted key written in it.
    int depth() const {
        int d = header_depth_ + top_dots_;
        for (const Level& level : levels_) {
            d += 1 + level.dots;
        }
        return d;
    }

    void check(int d) const {
        if (d > max_nesting_depth) {
            throw SceneError(std::string(path_) + ":" + std::to_string(line_) + ":" +
                             std::to_string(column_) + ": nesting deeper than " +
                             std::to_string(max_nesting_depth) +
                             " levels (parts of a dotted key or table header, inline tables "
                             "and arrays within each other)");
        }
    }

    void newline() {
        ++line_;
        column_ = 0;
        if (levels_.empty()) {
            top_dots_ = 0;
            in_key_ = true;
            line_start_ = true;
            header_ = false;
        }
    }

    void advance() {
        ++i_;
        // Continuation bytes of UTF-8 are not columns.
        if (i_ < text_.size() && (static_cast<unsigned char>(text_[i_]) & 0xC0) != 0x80) {
            ++column_;
        }
    }

    void skip_comment() {
        while (i_ < text_.size() && text_[i_] != '\n') {
            advance();
        }
    }

    bool at(std::string_view s) const { return text_.substr(i_, s.size()) == s; }

    // From the opening quote to after the closing one; basic strings ("…") have escapes,
    // literal strings ('…') have none; tripled quotes open multi-line strings.
    void skip_string(char quote) {
        const std::string triple(3, quote);
        const bool multi = at(triple);
        const std::size_t open = multi ? 3 : 1;
        for (std::size_t k = 0; k < open; ++k) {
            advance();
        }
        while (i_ < text_.size()) {
            const char c = text_[i_];
            if (c == '\\' && quote == '"') {
                advance();
                if (i_ < text_.size() && text_[i_] == '\n') {
                    ++line_;
                    column_ = 0;
                }
            } else if (multi && at(triple)) {
                // Up to two more quotes may end the string's content ("""a"""").
                std::size_t n = 0;
                while (i_ + n < text_.size() && text_[i_ + n] == quote && n < 5) {
                    ++n;
                }
                for (std::size_t k = 0; k < n; ++k) {
                    advance();
                }
                return;
            } else if (!multi && c == quote) {
                advance();
                return;
            } else if (c == '\n') {
                if (!multi) {
                    return; // unterminated: the parser reports it
                }
                ++line_;
                column_ = 0;
            }
            advance();
        }
    }

    std::string_view text_;
    std::string_view path_;
    std::size_t i_ = 0;
    int line_ = 1;
    int column_ = 1;
    bool line_start_ = true;
    bool in_key_ = true;
    bool header_ = false;
    int header_dots_ = 0;
    int header_depth_ = 0;
    int top_dots_ = 0;
    std::vector<Level> levels_;
};

} // namespace

void check_nesting(std::string_view text, std::string_view path) {
    NestingScan(text, path).run();
}

} // namespace grains
