#include "core/scene_overrides.hpp"

#include "core/errors.hpp"
#include "core/scene_limits.hpp"

#include <cctype>
#include <limits>
#include <vector>

namespace grains {

namespace {

struct PathStep {
    std::string key;
    long index = -1;    // >= 0 when the step selects an entry of an array of tables
    std::string digits; // the index as written, for messages
};

// An index of more digits than any array could hold is kept as out of range rather than
// converted (std::stol would throw on it).
long index_of(const std::string& digits) {
    constexpr std::size_t max_digits = 12;
    return digits.size() > max_digits ? std::numeric_limits<long>::max() : std::stol(digits);
}

[[noreturn]] void bad(const std::string& assignment, const std::string& what) {
    throw SceneError("--set " + assignment + ": " + what);
}

std::vector<PathStep> parse_path(const std::string& path, const std::string& assignment) {
    std::vector<PathStep> steps;
    std::size_t pos = 0;
    while (pos <= path.size()) {
        const std::size_t end = path.find('.', pos);
        std::string token =
            path.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
        if (token.empty()) {
            bad(assignment, "empty component in key '" + path + "'");
        }
        // grain[3] → grain, 3
        const std::size_t bracket = token.find('[');
        if (bracket != std::string::npos) {
            if (token.back() != ']' || bracket == 0) {
                bad(assignment, "malformed index in '" + token + "'");
            }
            const std::string digits = token.substr(bracket + 1, token.size() - bracket - 2);
            if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) {
                bad(assignment, "malformed index in '" + token + "'");
            }
            steps.push_back({token.substr(0, bracket), -1, ""});
            steps.push_back({"", index_of(digits), digits});
        } else if (!steps.empty() && token.find_first_not_of("0123456789") == std::string::npos) {
            steps.push_back({"", index_of(token), token});
        } else {
            steps.push_back({token, -1, ""});
        }
        if (end == std::string::npos) {
            break;
        }
        pos = end + 1;
    }
    if (steps.size() > static_cast<std::size_t>(max_nesting_depth)) {
        bad(assignment, "the key has " + std::to_string(steps.size()) + " parts: at most " +
                            std::to_string(max_nesting_depth) + " are allowed");
    }
    if (steps.back().index >= 0) {
        bad(assignment, "the key must end with a name, not an index");
    }
    return steps;
}

// A word or a file path (`hertz`, `run.h5`, `../runs/a.h5`, `/tmp/a.h5`): no TOML value starts
// with a letter, '_', '.' or '/' but true, false, inf and nan.
bool bare_word(const std::string& v) {
    const auto start = static_cast<unsigned char>(v.empty() ? '\0' : v[0]);
    if (v.empty() || !(std::isalpha(start) || start == '_' || start == '.' || start == '/')) {
        return false;
    }
    for (char c : v) {
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
              c == '/')) {
            return false;
        }
    }
    return v != "true" && v != "false" && v != "inf" && v != "nan";
}

} // namespace

void apply_override(toml::table& document, const std::string& assignment) {
    const std::size_t eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) {
        bad(assignment, "expected key=value");
    }
    const std::string path = assignment.substr(0, eq);
    std::string value = assignment.substr(eq + 1);
    if (value.empty()) {
        bad(assignment, "missing value after '='");
    }
    if (bare_word(value)) {
        value = "\"" + value + "\"";
    }
    toml::table parsed;
    try {
        // The source name makes every later message about this value name the override.
        parsed = toml::parse("value = " + value, "--set " + assignment);
    } catch (const toml::parse_error& e) {
        bad(assignment, "value is not valid TOML: " + std::string(e.description()));
    }
    toml::node* new_value = parsed.get("value");

    const std::vector<PathStep> steps = parse_path(path, assignment);
    toml::table* table = &document;
    std::string walked;
    for (std::size_t s = 0; s + 1 < steps.size(); ++s) {
        const PathStep& step = steps[s];
        if (step.index >= 0) {
            continue; // consumed with the preceding name
        }
        walked += (walked.empty() ? "" : ".") + step.key;
        toml::node* node = table->get(step.key);
        const bool indexed = steps[s + 1].index >= 0;
        if (indexed) {
            toml::array* array = node != nullptr ? node->as_array() : nullptr;
            if (array == nullptr || !array->is_array_of_tables()) {
                bad(assignment,
                    "'" + walked + "' is not an array of tables ([[" + step.key + "]])");
            }
            const long k = steps[s + 1].index;
            if (k >= static_cast<long>(array->size())) {
                const std::string range =
                    array->empty() ? "none" : "0 … " + std::to_string(array->size() - 1);
                bad(assignment, "index " + steps[s + 1].digits + " of [[" + step.key +
                                    "]] is out of range: there " +
                                    std::string(array->size() == 1 ? "is " : "are ") +
                                    std::to_string(array->size()) + " entries (indices " + range +
                                    ")");
            }
            table = array->get(static_cast<std::size_t>(k))->as_table();
            walked += "." + std::to_string(k);
        } else if (node == nullptr) {
            table = table->insert(step.key, toml::table{}).first->second.as_table();
        } else if (node->is_table()) {
            table = node->as_table();
        } else {
            bad(assignment, "'" + walked + "' is a value, not a table");
        }
    }
    const std::string& key = steps.back().key;
    const toml::node* existing = table->get(key);
    if (existing != nullptr && existing->is_table()) {
        bad(assignment, "'" + path + "' is a table; set one of its keys");
    }
    table->insert_or_assign(key, std::move(*new_value));
}

} // namespace grains
