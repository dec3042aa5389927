// Private to the scene module: the kinds of struct member an op option may set, as the parser,
// the descriptions, the cache key and the tests tell them apart. A member of any other type is
// a compile error in each of them (kUnhandledOptionMember), never silently skipped.
#pragma once

#include "geri/geometry/pipeline.h"
#include "geri/scene/geometry_ops.h"

#include <memory>
#include <type_traits>
#include <vector>

namespace geri::detail {

template <class T>
inline constexpr bool kUnhandledOptionMember = false;

template <class T>
constexpr GeometryOpParameter::Kind optionKind() {
  using Kind = GeometryOpParameter::Kind;
  if constexpr (std::is_same_v<T, bool>) return Kind::Boolean;
  else if constexpr (std::is_enum_v<T>) return Kind::String;
  else if constexpr (std::is_integral_v<T>) return Kind::Integer;
  else if constexpr (std::is_floating_point_v<T>) return Kind::Number;
  else if constexpr (std::is_same_v<T, std::vector<Crease>> || std::is_same_v<T, std::vector<CornerSharpness>>)
    return Kind::Array;
  else if constexpr (std::is_same_v<T, std::shared_ptr<const HeightField>>) return Kind::String;  // its path
  else static_assert(kUnhandledOptionMember<T>, "an op option of a type the scene module does not know");
}

}  // namespace geri::detail
