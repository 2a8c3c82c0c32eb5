#pragma once
// MethodHistory: what a method carries from one step to the next beyond State<D>, so that a run
// continued from a frame (`from = "run.h5"`, docs/scene-file.md) takes the very steps the
// uninterrupted run takes, bit for bit.
//
// It is method-neutral: the method's contact list (its keys, in the method's order) and named
// arrays of doubles, each rows × columns, row-major — per contact (rows = keys.size()), per
// grain, per wall, or a few scalars (one row). Every value a method keeps (half-step velocities,
// springs, percussions, counters, the Verlet list's reference positions) is a double or an
// integer below 2⁵³, so doubles hold it exactly. The run writer stores it as the `history`
// group of a frame (docs/output.md) and the reader gives it back; Method::history() fills one
// and Method::restore() takes one, so the same object also passes a method's history from one
// method instance to another in memory.
#include "core/contact_key.hpp"
#include "core/errors.hpp"
#include "core/space.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace grains {

struct HistoryArray {
    std::string name;
    std::size_t columns = 1;
    std::vector<double> values; // rows × columns
    std::size_t rows() const { return columns == 0 ? 0 : values.size() / columns; }
};

class MethodHistory {
  public:
    std::string method;           // the method that wrote it; empty: no history
    std::vector<ContactKey> keys; // its contact list, in its order
    std::vector<HistoryArray> arrays;

    bool empty() const { return method.empty(); }
    void clear() {
        method.clear();
        keys.clear();
        arrays.clear();
    }

    // T: an arithmetic type (one column) or a fixed-size Eigen vector (its size in columns).
    template <class T>
    void put(const std::string& name, std::span<const T> values) {
        HistoryArray& a = arrays.emplace_back();
        a.name = name;
        a.columns = columns_of<T>();
        a.values.reserve(values.size() * a.columns);
        for (const T& v : values) {
            if constexpr (std::is_arithmetic_v<T>) {
                a.values.push_back(static_cast<double>(v));
            } else {
                for (Eigen::Index k = 0; k < v.size(); ++k) {
                    a.values.push_back(v[k]);
                }
            }
        }
    }
    template <class T>
    void put(const std::string& name, const std::vector<T>& values) {
        put<T>(name, std::span<const T>(values));
    }
    template <class T>
    void put_scalar(const std::string& name, T value) {
        put<T>(name, std::span<const T>(&value, 1));
    }

    // The array `name` as `rows` values of T; SceneError if it is missing or of another shape.
    template <class T>
    std::vector<T> get(const std::string& name, std::size_t rows) const {
        const HistoryArray& a = find(name);
        const std::size_t columns = columns_of<T>();
        if (a.columns != columns || a.values.size() != rows * columns) {
            throw SceneError("history array '" + name + "' has " + std::to_string(a.rows()) +
                             " × " + std::to_string(a.columns) + " values, expected " +
                             std::to_string(rows) + " × " + std::to_string(columns));
        }
        std::vector<T> out(rows);
        for (std::size_t r = 0; r < rows; ++r) {
            if constexpr (std::is_arithmetic_v<T>) {
                out[r] = static_cast<T>(a.values[r]);
            } else {
                for (std::size_t k = 0; k < columns; ++k) {
                    out[r][static_cast<Eigen::Index>(k)] = a.values[r * columns + k];
                }
            }
        }
        return out;
    }
    template <class T>
    T get_scalar(const std::string& name) const {
        return get<T>(name, 1)[0];
    }

    const HistoryArray& find(const std::string& name) const {
        for (const HistoryArray& a : arrays) {
            if (a.name == name) {
                return a;
            }
        }
        throw SceneError("the " + (method.empty() ? std::string("method's") : method) +
                         " history has no array '" + name + "'");
    }

  private:
    template <class T>
    static constexpr std::size_t columns_of() {
        if constexpr (std::is_arithmetic_v<T>) {
            return 1;
        } else {
            return static_cast<std::size_t>(T::SizeAtCompileTime);
        }
    }
};

} // namespace grains
