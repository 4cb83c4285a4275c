// One schema per config section: each key written once, as a row of constant data (its YAML
// name, the struct member it fills, its type, range, unit and a one-line description), from which
// everything else is made: the loader's key set and reads (app/config.cpp), the range checks of
// the section's validate() (check_keys below), the bindings' dicts and `quadctl config
// --describe`, which docs/configuration.md's reference is generated from. A section's schema sits
// beside its struct (control/controller_schema.cpp, estimation/leg_inertial_odometry.cpp,
// backends/go1/go1_sensor_model.cpp, backends/mujoco/sim_world.cpp, app/config_schema.cpp); this
// file is the machinery, without YAML.
//
// A row names its member by a path of member pointers from the section's root struct:
//   number<&ControllerSettings::gait, &GaitSettings::occupancy>("occupancy", open(0, 1), "", "beta_t")
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "common/range.hpp"

namespace quadctl::schema {

// The member at the end of a path of member pointers, e.g. Path<&A::b, &B::c>::at(a) is a.b.c.
template <auto... M>
struct Path {
  template <class R>
  static auto& at(R& r) {
    return (r.*....*M);  // a fold over .*: ((r.*M1).*M2)...
  }
  // The same with its type spelled out, whose address a function pointer takes (clang takes none
  // of a function with a deduced return type).
  template <class R, class T>
  static T& ref(R& r) {
    return at(r);
  }
};

// A typed member of a section's root struct, for reading and writing.
template <class Root, class T>
struct Field {
  T& (*at)(Root&);
  const T& (*get)(const Root&);
};

// An enum, read and written by name.
template <class Root>
struct Choice {
  const char* (*get)(const Root&);
  void (*set)(Root&, const std::string&);  // throws std::invalid_argument for an unknown name
  const char* names;                       // what a file may say, e.g. "walk | trot"
};

// The kinds of value a key holds: a number, a whole number, a seed (whole, >= 0), a flag, a model
// file's path, 3 or 4 numbers, a 3x3 gain (3 numbers for its diagonal, or 3 rows) or a name.
template <class Root>
using Value =
    std::variant<Field<Root, double>, Field<Root, int>, Field<Root, uint64_t>, Field<Root, bool>,
                 Field<Root, std::string>, Field<Root, Eigen::Vector3d>, Field<Root, std::array<double, 3>>,
                 Field<Root, std::array<double, 4>>, Field<Root, Eigen::Matrix3d>, Choice<Root>>;

template <class Root>
struct Key {
  const char* name;  // in its section, as in the YAML file
  Value<Root> value;
  Range range;       // of each of its numbers (a gain: the diagonal's; the rest within +- its upper end)
  const char* unit;  // "" if none
  const char* help;  // one line
};

template <class Root>
struct Section {
  const char* name;
  std::vector<Key<Root>> keys;
};

// ---- building rows ---------------------------------------------------------------------------

template <class>
struct MemberOf;
template <class C, class T>
struct MemberOf<T C::*> {
  using Class = C;
};
template <auto First, auto...>
struct FirstClass {
  using type = typename MemberOf<decltype(First)>::Class;
};
template <auto... M>
using RootOf = typename FirstClass<M...>::type;

template <auto... M>
auto field() {
  using Root = RootOf<M...>;
  using T = std::remove_reference_t<decltype(Path<M...>::at(std::declval<Root&>()))>;
  return Field<Root, T>{&Path<M...>::template ref<Root, T>, &Path<M...>::template ref<const Root, const T>};
}

template <auto... M>
using TypeOf = std::remove_reference_t<decltype(Path<M...>::at(std::declval<RootOf<M...>&>()))>;
template <class T>
inline constexpr bool kUnranged =
    std::is_same_v<T, bool> || std::is_same_v<T, uint64_t> || std::is_same_v<T, std::string>;

// A number, a whole number, a list of numbers or a gain, each number within `range`.
template <auto... M>
Key<RootOf<M...>> number(const char* name, Range range, const char* unit, const char* help) {
  static_assert(!kUnranged<TypeOf<M...>>, "a flag, a seed or a file has no range: plain<>");
  return {name, field<M...>(), range, unit, help};
}
// A value without a range: a flag, a seed, a model file.
template <auto... M>
Key<RootOf<M...>> plain(const char* name, const char* help) {
  static_assert(kUnranged<TypeOf<M...>>, "a number has a range: number<>");
  return {name, field<M...>(), Range{}, "", help};
}
// An enum by name: Name(value) gives its name, FromName(text) the value (throwing
// std::invalid_argument for an unknown one); `names` lists them for the reference.
template <auto Name, auto FromName, auto... M>
Key<RootOf<M...>> choice(const char* name, const char* names, const char* help) {
  using Root = RootOf<M...>;
  Choice<Root> c{[](const Root& r) -> const char* { return Name(Path<M...>::at(r)); },
                 [](Root& r, const std::string& text) { Path<M...>::at(r) = FromName(text); }, names};
  return {name, c, Range{}, "", help};
}

// ---- using them --------------------------------------------------------------------------------

template <class T>
inline constexpr bool kIsList =
    std::is_same_v<T, Eigen::Vector3d> || std::is_same_v<T, std::array<double, 3>> ||
    std::is_same_v<T, std::array<double, 4>>;

// K_xd, B_xd: the diagonal within `diagonal`, the other entries within +- its upper end, symmetric.
inline void check_gain(const Eigen::Matrix3d& M, const Range& diagonal, const std::string& key) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      check_range(M(r, c), r == c ? diagonal : closed(-diagonal.hi, diagonal.hi),
                  key + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  if (!M.isApprox(M.transpose(), 1e-12)) throw std::invalid_argument(key + ": the matrix must be symmetric");
}

// Every number of every key of `s` within its range; throws std::invalid_argument
// "<section>.<key>[i]: value <v> is out of range <interval>" (check_range) for the first one not.
template <class Root>
void check_keys(const Section<Root>& s, const Root& root) {
  for (const Key<Root>& k : s.keys) {
    const std::string key = std::string(s.name) + "." + k.name;
    std::visit(
        [&](const auto& f) {
          using F = std::decay_t<decltype(f)>;
          if constexpr (std::is_same_v<F, Field<Root, double>> || std::is_same_v<F, Field<Root, int>>)
            check_range(static_cast<double>(f.get(root)), k.range, key);
          else if constexpr (std::is_same_v<F, Field<Root, Eigen::Matrix3d>>)
            check_gain(f.get(root), k.range, key);
          else if constexpr (!std::is_same_v<F, Choice<Root>>) {
            using T = std::decay_t<decltype(f.get(root))>;
            if constexpr (kIsList<T>) check_range(f.get(root), k.range, key);
          }
        },
        k.value);
  }
}

// The kind of a key's value, for the reference: "number", "whole number", "3 numbers", ...
template <class Root>
std::string type_text(const Key<Root>& k) {
  return std::visit(
      [](const auto& f) -> std::string {
        using F = std::decay_t<decltype(f)>;
        if constexpr (std::is_same_v<F, Choice<Root>>) {
          return f.names;
        } else {
          using T = std::decay_t<decltype(f.get(std::declval<const Root&>()))>;
          if constexpr (std::is_same_v<T, double>) return "number";
          if constexpr (std::is_same_v<T, int>) return "whole number";
          if constexpr (std::is_same_v<T, uint64_t>) return "whole number >= 0";
          if constexpr (std::is_same_v<T, bool>) return "true | false";
          if constexpr (std::is_same_v<T, std::string>) return "file";
          if constexpr (std::is_same_v<T, Eigen::Vector3d> || std::is_same_v<T, std::array<double, 3>>)
            return "3 numbers";
          if constexpr (std::is_same_v<T, std::array<double, 4>>) return "4 numbers";
          if constexpr (std::is_same_v<T, Eigen::Matrix3d>) return "3x3 gain";
        }
      },
      k.value);
}

// The interval of a key's numbers ("" for a flag, a name, a seed or a file).
template <class Root>
std::string range_text(const Key<Root>& k) {
  const bool ranged = std::visit(
      [](const auto& f) {
        using F = std::decay_t<decltype(f)>;
        if constexpr (std::is_same_v<F, Choice<Root>>) {
          return false;
        } else {
          using T = std::decay_t<decltype(f.get(std::declval<const Root&>()))>;
          return std::is_same_v<T, double> || std::is_same_v<T, int> || kIsList<T> ||
                 std::is_same_v<T, Eigen::Matrix3d>;
        }
      },
      k.value);
  return ranged ? quadctl::range_text(k.range) : "";
}

}  // namespace quadctl::schema
