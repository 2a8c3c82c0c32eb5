#include "core/toml_fields.hpp"

#include "core/errors.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace grains {

bool Range::contains(double x) const {
    if (infinity && std::isinf(x) && x > 0.0) {
        return true;
    }
    if (!std::isfinite(x)) {
        return false;
    }
    if (min && (min_open ? !(x > *min) : !(x >= *min))) {
        return false;
    }
    if (max && (max_open ? !(x < *max) : !(x <= *max))) {
        return false;
    }
    return true;
}

namespace {

std::string number_text(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
}

// Levenshtein distance, for "did you mean" suggestions on unknown keys.
std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) {
        row[j] = j;
    }
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = up;
        }
    }
    return row[b.size()];
}

const char* type_name(const toml::node& node) {
    switch (node.type()) {
    case toml::node_type::table:
        return "a table";
    case toml::node_type::array:
        return "an array";
    case toml::node_type::string:
        return "a string";
    case toml::node_type::integer:
        return "an integer";
    case toml::node_type::floating_point:
        return "a number";
    case toml::node_type::boolean:
        return "a boolean";
    default:
        return "a date or time";
    }
}

std::optional<double> as_number(const toml::node& node) {
    if (const auto* f = node.as_floating_point()) {
        return f->get();
    }
    if (const auto* i = node.as_integer()) {
        return static_cast<double>(i->get());
    }
    return std::nullopt;
}

} // namespace

std::string Range::describe() const {
    if (min && max) {
        return "in " + std::string(min_open ? "(" : "[") + number_text(*min) + ", " +
               number_text(*max) + (max_open ? ")" : "]");
    }
    if (min) {
        return std::string(min_open ? "> " : ">= ") + number_text(*min) +
               (infinity ? " (inf allowed)" : "");
    }
    if (max) {
        return std::string(max_open ? "< " : "<= ") + number_text(*max);
    }
    return "finite";
}

std::string where(const toml::source_region& source, std::string_view fallback_path) {
    const std::string path = source.path ? *source.path : std::string(fallback_path);
    if (path.rfind("--set ", 0) == 0) {
        return path + ": ";
    }
    if (source.begin.line == 0) {
        return path + ": ";
    }
    return path + ":" + std::to_string(source.begin.line) + ":" +
           std::to_string(source.begin.column) + ": ";
}

std::string value_text(const toml::node& node, std::string_view text) {
    const toml::source_region& source = node.source();
    std::string raw;
    const std::string path = source.path ? *source.path : std::string();
    if (path.rfind("--set ", 0) == 0 && path.find('=') != std::string::npos) {
        raw = path.substr(path.find('=') + 1);
    } else if (source.begin.line > 0 && source.end.line >= source.begin.line) {
        // Walk to the region's first line, then copy up to its (exclusive) end position.
        std::size_t at = 0;
        for (toml::source_index line = 1; line < source.begin.line && at < text.size(); ++at) {
            line += text[at] == '\n';
        }
        at += source.begin.column - 1;
        toml::source_index line = source.begin.line;
        toml::source_index column = source.begin.column;
        while (at < text.size() && (line < source.end.line ||
                                    (line == source.end.line && column < source.end.column))) {
            raw += text[at];
            if (text[at] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
            ++at;
        }
    }
    if (raw.empty()) {
        std::ostringstream s;
        node.visit([&](const auto& v) { s << toml::toml_formatter(v, toml::format_flags::none); });
        raw = s.str();
    }
    std::string folded;
    for (char c : raw) {
        const bool space = c == ' ' || c == '\t' || c == '\n' || c == '\r';
        if (space && (folded.empty() || folded.back() == ' ')) {
            continue;
        }
        folded += space ? ' ' : c;
    }
    while (!folded.empty() && folded.back() == ' ') {
        folded.pop_back();
    }
    if (folded.size() > 60) {
        folded = folded.substr(0, 57) + "...";
    }
    return folded;
}

TomlFields::TomlFields(const toml::table& table, std::string label, std::string path,
                       std::string_view text)
    : table_(table), label_(std::move(label)), path_(std::move(path)), text_(text) {}

bool TomlFields::has(std::string_view key) const {
    return table_.get(key) != nullptr;
}

const toml::node* TomlFields::raw(std::string_view key) {
    read_.emplace_back(key);
    return table_.get(key);
}

std::string TomlFields::position() const {
    // A missing top-level key is the whole file's fault, not its first line's.
    return label_.empty() ? path_ + ": " : where(table_.source(), path_);
}

void TomlFields::fail(std::string_view key, std::string_view what) const {
    const toml::node* node = table_.get(key);
    if (node == nullptr) {
        fail_table(std::string(key) + ": " + std::string(what));
    }
    throw SceneError(where(node->source(), path_) + prefix() + std::string(key) + " = " +
                     value_text(*node, text_) + ": " + std::string(what));
}

void TomlFields::fail_table(std::string_view what) const {
    throw SceneError(position() + prefix() + std::string(what));
}

void TomlFields::missing(std::string_view key) const {
    // A required key is most often missing because it was misspelt: name the misspelling.
    for (auto&& [other, value] : table_) {
        if (edit_distance(other.str(), key) < 3) {
            const toml::source_region& source =
                other.source().begin.line > 0 ? other.source() : value.source();
            throw SceneError(where(source, path_) + prefix() + "unknown key '" +
                             std::string(other.str()) + "' (did you mean '" + std::string(key) +
                             "'? it is required)");
        }
    }
    fail_table("missing required key '" + std::string(key) + "'");
}

void TomlFields::wrong(std::string_view key, const toml::node& node,
                       std::string_view expected) const {
    throw SceneError(where(node.source(), path_) + prefix() + std::string(key) + " = " +
                     value_text(node, text_) + ": expected " + std::string(expected) + ", found " +
                     type_name(node));
}

double TomlFields::number(std::string_view key, Range range, std::optional<double> fallback) {
    const toml::node* node = raw(key);
    if (node == nullptr) {
        if (!fallback) {
            missing(key);
        }
        return *fallback;
    }
    const std::optional<double> x = as_number(*node);
    if (!x) {
        wrong(key, *node, "a number " + range.describe());
    }
    if (!range.contains(*x)) {
        fail(key, "must be " + range.describe());
    }
    return *x;
}

std::int64_t TomlFields::integer(std::string_view key, std::int64_t min, std::int64_t max,
                                 std::optional<std::int64_t> fallback) {
    const toml::node* node = raw(key);
    if (node == nullptr) {
        if (!fallback) {
            missing(key);
        }
        return *fallback;
    }
    const auto* i = node->as_integer();
    const std::string range = "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    if (i == nullptr) {
        wrong(key, *node, "an integer " + range);
    }
    if (i->get() < min || i->get() > max) {
        fail(key, "must be an integer " + range);
    }
    return i->get();
}

bool TomlFields::boolean(std::string_view key, std::optional<bool> fallback) {
    const toml::node* node = raw(key);
    if (node == nullptr) {
        if (!fallback) {
            missing(key);
        }
        return *fallback;
    }
    const auto* b = node->as_boolean();
    if (b == nullptr) {
        wrong(key, *node, "true or false");
    }
    return b->get();
}

std::string TomlFields::string(std::string_view key, std::optional<std::string> fallback) {
    const toml::node* node = raw(key);
    if (node == nullptr) {
        if (!fallback) {
            missing(key);
        }
        return *fallback;
    }
    const auto* s = node->as_string();
    if (s == nullptr) {
        wrong(key, *node, "a string");
    }
    return s->get();
}

std::string TomlFields::choice(std::string_view key, const std::vector<std::string>& allowed,
                               std::optional<std::string> fallback) {
    std::string list;
    for (const std::string& a : allowed) {
        list += (list.empty() ? "\"" : ", \"") + a + "\"";
    }
    const toml::node* node = table_.get(key);
    if (node != nullptr && node->as_string() == nullptr) {
        wrong(key, *node, "one of " + list);
    }
    const std::string value = string(key, std::move(fallback));
    if (std::find(allowed.begin(), allowed.end(), value) == allowed.end()) {
        fail(key, "must be one of " + list);
    }
    return value;
}

std::vector<double> TomlFields::numbers(std::string_view key, std::size_t length,
                                        std::optional<std::vector<double>> fallback) {
    const toml::node* node = raw(key);
    if (node == nullptr) {
        if (!fallback) {
            missing(key);
        }
        return *fallback;
    }
    const std::string expected = "an array of " + std::to_string(length) + " numbers";
    const auto* array = node->as_array();
    if (array == nullptr) {
        wrong(key, *node, expected);
    }
    if (array->size() != length) {
        fail(key, "expected " + expected + " (dimension " + std::to_string(length) + "), found " +
                      std::to_string(array->size()));
    }
    std::vector<double> out;
    out.reserve(length);
    for (const toml::node& element : *array) {
        const std::optional<double> x = as_number(element);
        if (!x) {
            fail(key, "expected " + expected + ", found " + type_name(element) + " in it");
        }
        if (!std::isfinite(*x)) {
            fail(key, "every component must be finite");
        }
        out.push_back(*x);
    }
    return out;
}

const toml::array* TomlFields::table_array(std::string_view key) {
    const toml::node* node = raw(key);
    if (node == nullptr) {
        return nullptr;
    }
    if (node->is_table()) {
        fail(key, "expected an array of tables: write [[" + std::string(key) + "]]");
    }
    if (!node->is_array_of_tables()) {
        fail(key, "expected an array of tables [[" + std::string(key) + "]]");
    }
    return node->as_array();
}

std::vector<std::string> TomlFields::strings(std::string_view key,
                                             std::optional<std::vector<std::string>> fallback) {
    const toml::node* node = raw(key);
    if (node == nullptr) {
        if (!fallback) {
            missing(key);
        }
        return *fallback;
    }
    const auto* array = node->as_array();
    if (array == nullptr) {
        wrong(key, *node, "an array of strings");
    }
    if (array->empty()) {
        fail(key, "expected an array of at least one string, found an empty one");
    }
    std::vector<std::string> out;
    for (const toml::node& element : *array) {
        const auto* s = element.as_string();
        if (s == nullptr) {
            fail(key, std::string("expected an array of strings, found ") + type_name(element) +
                          " in it");
        }
        out.push_back(s->get());
    }
    return out;
}

std::vector<double> TomlFields::number_list(std::string_view key,
                                            std::optional<std::vector<double>> fallback) {
    // The length is the array's own; numbers() then checks the elements (or gives the
    // fallback when the key is absent).
    const toml::node* node = raw(key);
    const auto* array = node == nullptr ? nullptr : node->as_array();
    if (node != nullptr && (array == nullptr || array->empty())) {
        wrong(key, *node, "an array of at least one number");
    }
    return numbers(key, array == nullptr ? 0 : array->size(), std::move(fallback));
}

std::vector<bool> TomlFields::booleans(std::string_view key, std::size_t length,
                                       std::optional<std::vector<bool>> fallback) {
    const toml::node* node = raw(key);
    if (node == nullptr) {
        if (!fallback) {
            missing(key);
        }
        return *fallback;
    }
    const std::string expected = "an array of " + std::to_string(length) + " booleans";
    const auto* array = node->as_array();
    if (array == nullptr) {
        wrong(key, *node, expected);
    }
    if (array->size() != length) {
        fail(key, "expected " + expected + ", found " + std::to_string(array->size()));
    }
    std::vector<bool> out;
    for (const toml::node& element : *array) {
        const auto* b = element.as_boolean();
        if (b == nullptr) {
            fail(key, "expected " + expected + ", found " + type_name(element) + " in it");
        }
        out.push_back(b->get());
    }
    return out;
}

void TomlFields::finish() const {
    for (auto&& [key, value] : table_) {
        const std::string_view name = key.str();
        if (std::find(read_.begin(), read_.end(), name) != read_.end()) {
            continue;
        }
        std::vector<std::string_view> allowed_keys;
        for (const std::string& candidate : read_) {
            if (std::find(allowed_keys.begin(), allowed_keys.end(), candidate) ==
                allowed_keys.end()) {
                allowed_keys.push_back(candidate);
            }
        }
        std::string best;
        std::size_t best_distance = 3; // suggest only close spellings
        std::string allowed;
        for (std::string_view candidate : allowed_keys) {
            allowed += (allowed.empty() ? "" : ", ") + std::string(candidate);
            const std::size_t d = edit_distance(name, candidate);
            if (d < best_distance) {
                best_distance = d;
                best = candidate;
            }
        }
        // A key created by a --set override has no position of its own; its value has.
        const toml::source_region& source =
            key.source().begin.line > 0 ? key.source() : value.source();
        std::string message =
            where(source, path_) + prefix() + "unknown key '" + std::string(name) + "'";
        message += best.empty() ? " (" : " (did you mean '" + best + "'? ";
        message += allowed.empty() ? "this table takes no keys)" : "allowed: " + allowed + ")";
        throw SceneError(message);
    }
}

} // namespace grains
