// Span<T>: a pointer and a count, the C++17 stand-in for std::span.
#pragma once

#include <cstddef>
#include <type_traits>
#include <utility>

namespace hybridloc {

template <typename T>
class Span {
 public:
  constexpr Span() = default;
  constexpr Span(T* data, std::size_t size) : data_(data), size_(size) {}
  template <std::size_t N>
  constexpr Span(T (&array)[N]) : data_(array), size_(N) {}  // NOLINT: implicit by design
  // Any container with data() and size() (StaticVector, std::vector in host code).
  template <typename C, typename = decltype(static_cast<T*>(std::declval<C&>().data()))>
  constexpr Span(C& c) : data_(c.data()), size_(c.size()) {}  // NOLINT: implicit by design

  // Span<T> -> Span<const T>.
  template <typename U, typename = std::enable_if_t<std::is_convertible_v<U (*)[], T (*)[]>>>
  constexpr Span(const Span<U>& other) : data_(other.data()), size_(other.size()) {}  // NOLINT

  constexpr T* data() const { return data_; }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const { return data_[i]; }
  constexpr T* begin() const { return data_; }
  constexpr T* end() const { return data_ + size_; }
  constexpr Span subspan(std::size_t offset, std::size_t count) const {
    return offset >= size_ ? Span() : Span(data_ + offset, count < size_ - offset ? count : size_ - offset);
  }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace hybridloc
