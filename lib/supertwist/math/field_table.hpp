// Field tables: the one list of a params struct's fields. Each field is stated once, with the key a
// user writes for it, its unit, the range allowed in that unit and the scale from the written value
// to the stored one (an angle written in degrees and stored in radians has scale kDegree). A struct
// states its table as
//
//   static constexpr const char* kSection = "stc";  // its keys are "stc.<key>"
//   template <class Self, class V>                    // Self: the struct, const or not
//   static void visit_fields(Self& p, V&& v) {
//     v(Field{"max_tilt_deg", "deg", Range::left_open(0.0, 89.9), kDegree}, p.max_tilt_rad);
//     ...
//   }
//
// listing the fields in the order they are written out. Whatever reads the struct from a file,
// writes it back, or checks it (check_fields() below, which every validate() calls) walks that
// one list, so a key, a unit or a range is never written twice and a value that a reader accepts
// cannot fail validate() under another name. A table knows nothing of file formats.
//
// A visitor is called as v(const Field&, M& member) with M one of:
//   Scalar  one number;
//   Vec3    three numbers [x, y, z], each in the range ("key[0]", "key[1]", "key[2]");
//   int     an integer (the range's ends are integers);
//   Mat3    a diagonal matrix, given by its diagonal as for a Vec3 (the off-diagonal terms are 0);
//   bool    a switch, written true or false (its range and unit are not used).
// Rules across fields (thrust_max > thrust_min, rates dividing the physics rate, ...) are not in
// the table: each validate() states them once, after check_fields(), throwing FieldError too.
#pragma once

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::fields {

inline constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();
/// Scale of a field written in degrees and stored in radians.
inline constexpr Scalar kDegree = kPi / 180.0;

/// An allowed interval with open or closed ends, in the unit the user writes.
struct Range {
  Scalar lo = -kInf;
  Scalar hi = kInf;
  bool lo_open = false;
  bool hi_open = false;

  static constexpr Range closed(Scalar lo, Scalar hi) { return {lo, hi, false, false}; }
  static constexpr Range open(Scalar lo, Scalar hi) { return {lo, hi, true, true}; }
  /// (lo, hi]: e.g. a gain that must be > 0.
  static constexpr Range left_open(Scalar lo, Scalar hi) { return {lo, hi, true, false}; }
  /// (0, hi].
  static constexpr Range positive(Scalar hi = kInf) { return {0.0, hi, true, false}; }
  /// [0, hi].
  static constexpr Range non_negative(Scalar hi = kInf) { return {0.0, hi, false, false}; }

  [[nodiscard]] bool contains(Scalar v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  /// The same interval in the stored unit (ends multiplied by scale > 0).
  [[nodiscard]] Range scaled(Scalar scale) const {
    return {lo * scale, hi * scale, lo_open, hi_open};
  }
  /// "(0, 1000]", "[-inf, 5]"; integer ends without a decimal form ("[1, 1000000]").
  [[nodiscard]] std::string describe(bool integer = false) const {
    auto end = [integer](Scalar v, const char* inf) -> std::string {
      if (std::isinf(v)) return inf;
      return integer ? std::to_string(static_cast<long long>(v)) : check::format_value(v);
    };
    return std::string(lo_open ? "(" : "[") + end(lo, "-inf") + ", " + end(hi, "inf") +
           (hi_open ? ")" : "]");
  }
};

/// One row of a field table.
struct Field {
  const char* key = "";   ///< As written ("max_tilt_deg"); the full key is "<kSection>.<key>".
  const char* unit = "";  ///< Of the written value ("deg", "kg", "N"; "" when dimensionless).
  Range range{};          ///< Allowed written values. Every value must also be finite.
  Scalar scale = 1.0;     ///< stored = written * scale (> 0).
  /// NaN is allowed and means "not given, derived from other fields" (e.g. the initial position).
  bool nan_means_unset = false;

  /// " (allowed (0, 89.9] deg)": the range and unit as error messages state them.
  [[nodiscard]] std::string allowed(bool integer = false) const {
    return " (allowed " + range.describe(integer) +
           (*unit ? std::string(" ") + unit : std::string()) + ")";
  }
  /// True if a stored value is allowed (NaN only when nan_means_unset).
  [[nodiscard]] bool accepts_stored(Scalar v) const {
    if (nan_means_unset && std::isnan(v)) return true;
    return std::isfinite(v) && range.scaled(scale).contains(v);
  }
  /// True if a written value is allowed, and so is the stored value it becomes (no rounding at an
  /// end of the range can make validate() refuse what a reader took).
  [[nodiscard]] bool accepts_written(Scalar w) const {
    return std::isfinite(w) && range.contains(w) && accepts_stored(w * scale);
  }
  /// "-0.8 is out of range (allowed (0, 1000] kg)" for a written value.
  [[nodiscard]] std::string out_of_range(Scalar written) const {
    return check::format_value(written) + " is out of range" + allowed();
  }
};

/// A params struct that fails its checks: what() is "KEY: PROBLEM", KEY the full key as a user
/// writes it ("stc.max_tilt_deg", "vehicle.inertia[2]", or a section name such as "vehicle" for a
/// rule across its fields), PROBLEM e.g. "0.05 is out of range (allowed (0, 89.9] deg)".
class FieldError : public std::invalid_argument {
 public:
  FieldError(std::string key, std::string problem)
      : std::invalid_argument(key + ": " + problem),
        key_(std::move(key)),
        problem_(std::move(problem)) {}
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] const std::string& problem() const noexcept { return problem_; }

 private:
  std::string key_;
  std::string problem_;
};

/// "section.key" (or "key" at the top level).
inline std::string full_key(std::string_view section, const char* key) {
  return section.empty() ? std::string(key) : std::string(section) + "." + key;
}
/// "section.key[i]".
inline std::string element_key(std::string_view section, const char* key, int i) {
  return full_key(section, key) + "[" + std::to_string(i) + "]";
}

/// The visitor of check_fields(): throws FieldError for the first field out of its range.
class Checker {
 public:
  explicit Checker(std::string_view section) : section_(section) {}
  void operator()(const Field& f, const Scalar& v) const {
    scalar(f, v, full_key(section_, f.key));
  }
  void operator()(const Field& f, const Vec3& v) const {
    for (int i = 0; i < 3; ++i) scalar(f, v(i), element_key(section_, f.key, i));
  }
  void operator()(const Field& f, const Mat3& m) const {
    for (int i = 0; i < 3; ++i) scalar(f, m(i, i), element_key(section_, f.key, i));
  }
  void operator()(const Field& /*f*/, const bool& /*v*/) const {}  // every value is allowed
  void operator()(const Field& f, const int& v) const {
    if (!f.range.contains(static_cast<Scalar>(v))) {
      throw FieldError(full_key(section_, f.key),
                       std::to_string(v) + " is out of range" + f.allowed(true));
    }
  }

 private:
  void scalar(const Field& f, Scalar v, const std::string& key) const {
    if (f.accepts_stored(v)) return;
    const Scalar written = v / f.scale;
    if (!std::isfinite(v))
      throw FieldError(key, check::format_value(written) + " is not finite" + f.allowed());
    throw FieldError(key, f.out_of_range(written));
  }
  std::string_view section_;
};

/// Checks every field of p against T's table; throws FieldError naming "<section>.<key>".
template <class T>
void check_fields(const T& p, std::string_view section = T::kSection) {
  T::visit_fields(p, Checker(section));
}

/// Every field of a equals the same field of b (bitwise for numbers: -0 and NaN are told apart).
template <class T>
bool same_fields(const T& a, const T& b) {
  std::vector<Scalar> va, vb;
  const auto collect = [](std::vector<Scalar>& out) {
    return [&out](const Field&, const auto& v) {
      using V = std::decay_t<decltype(v)>;
      if constexpr (std::is_same_v<V, Vec3>) {
        out.insert(out.end(), v.data(), v.data() + 3);
      } else if constexpr (std::is_same_v<V, Mat3>) {
        out.insert(out.end(), v.data(), v.data() + 9);
      } else {
        out.push_back(static_cast<Scalar>(v));
      }
    };
  };
  T::visit_fields(a, collect(va));
  T::visit_fields(b, collect(vb));
  return va.size() == vb.size() &&
         std::memcmp(va.data(), vb.data(), va.size() * sizeof(Scalar)) == 0;
}

}  // namespace supertwist::fields
