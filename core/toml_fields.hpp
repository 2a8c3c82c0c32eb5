#pragma once
// Reading one TOML table key by key, with the checks every scene key goes through: its type, its
// range, its length for vectors, and — once the table has been read — that no key was left
// unread (a typo must not pass silently). Errors are SceneError with one line:
//
//     scene.toml:12:6: [law] kn = -1: must be > 0
//     scene.toml:7:1: [law] unknown key 'kn_' (did you mean 'kn'? allowed: kn, kt, ...)
//
// Values given on the command line (--set key=value) carry the source name "--set KEY=VALUE"
// and are reported as such instead of a file position.
#include "core/space.hpp"

#include <toml++/toml.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace grains {

// An interval of allowed values; printed in messages as "> 0", "in [0, 1]", "in (0, 0.5)"...
struct Range {
    std::optional<double> min;
    std::optional<double> max;
    bool min_open = false;
    bool max_open = false;
    bool infinity = false; // +∞ is allowed

    static Range positive() { return {0.0, std::nullopt, true, false}; }
    static Range non_negative() { return {0.0, std::nullopt, false, false}; }
    static Range closed(double a, double b) { return {a, b, false, false}; }
    static Range open(double a, double b) { return {a, b, true, true}; }
    static Range any() { return {}; }
    // > 0, +∞ allowed (a rigid wall's modulus).
    static Range positive_or_infinite() { return {0.0, std::nullopt, true, false, true}; }

    bool contains(double x) const;
    std::string describe() const;
};

// "file:line:column: " for a node, or "--set KEY=VALUE: " for an override, or "file: " when the
// node has no position (an implicit table).
std::string where(const toml::source_region& source, std::string_view fallback_path);

class TomlFields {
  public:
    // `label` names the table in messages: "[law]", "[[grain]] 3", or "" for the top level.
    // `text` is the document the table was parsed from, to quote values as they were written.
    TomlFields(const toml::table& table, std::string label, std::string path,
               std::string_view text);

    bool has(std::string_view key) const;
    const toml::node* raw(std::string_view key); // marks the key as read

    double number(std::string_view key, Range range, std::optional<double> fallback = {});
    std::int64_t integer(std::string_view key, std::int64_t min, std::int64_t max,
                         std::optional<std::int64_t> fallback = {});
    bool boolean(std::string_view key, std::optional<bool> fallback = {});
    std::string choice(std::string_view key, const std::vector<std::string>& allowed,
                       std::optional<std::string> fallback = {});
    std::string string(std::string_view key, std::optional<std::string> fallback = {});
    std::vector<double> numbers(std::string_view key, std::size_t length,
                                std::optional<std::vector<double>> fallback = {});
    std::vector<bool> booleans(std::string_view key, std::size_t length,
                               std::optional<std::vector<bool>> fallback = {});
    // Lists of any length (at least one element).
    std::vector<std::string> strings(std::string_view key,
                                     std::optional<std::vector<std::string>> fallback = {});
    std::vector<double> number_list(std::string_view key,
                                    std::optional<std::vector<double>> fallback = {});
    // An array of tables [[key]] (nullptr when absent); a single table [key] or any other
    // value is an error.
    const toml::array* table_array(std::string_view key);

    template <int D>
    Vec<D> vector(std::string_view key, std::optional<Vec<D>> fallback = {}) {
        std::optional<std::vector<double>> f;
        if (fallback) {
            f = std::vector<double>(fallback->data(), fallback->data() + D);
        }
        const std::vector<double> v = numbers(key, D, f);
        return Eigen::Map<const Vec<D>>(v.data());
    }

    // Every key of the table must have been read: throws on the first one that was not.
    void finish() const;

    // Errors about a key that was read, or about the table as a whole.
    [[noreturn]] void fail(std::string_view key, std::string_view what) const;
    [[noreturn]] void fail_table(std::string_view what) const;

    const std::string& label() const { return label_; }
    std::string position() const; // of the table itself

  private:
    std::string prefix() const { return label_.empty() ? "" : label_ + " "; }
    [[noreturn]] void missing(std::string_view key) const;
    [[noreturn]] void wrong(std::string_view key, const toml::node& node,
                            std::string_view expected) const;

    const toml::table& table_;
    std::string label_;
    std::string path_;
    std::string_view text_;
    std::vector<std::string> read_;
};

// Text of a value as written in `text` (or in its --set override), for messages: "-1",
// "[1.0, 2.0]", "\"herz\"". Runs of white space are folded and long values shortened.
std::string value_text(const toml::node& node, std::string_view text);

} // namespace grains
