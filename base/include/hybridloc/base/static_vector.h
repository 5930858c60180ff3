// StaticVector<T, N>: a vector with its storage inside the object and a fixed capacity N.
// Pushing past the capacity does not grow: it returns Status::kCapacityExceeded and
// raises overflow_count(), the number of refused pushes since the last clear(): a
// vector that is refilled for every request reports each request's overflow.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc {

// Size-erased base: code that only needs to read or append takes a VectorRef<T>&
// and works for every capacity, so it is compiled once.
template <typename T>
class VectorRef {
 public:
  VectorRef(const VectorRef&) = delete;
  VectorRef& operator=(const VectorRef&) = delete;

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == capacity_; }
  std::uint32_t overflow_count() const { return overflow_count_; }

  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }
  T& back() { return data_[size_ - 1]; }
  const T& back() const { return data_[size_ - 1]; }

  void clear() {
    size_ = 0;
    overflow_count_ = 0;
  }
  Status push_back(const T& value) {
    if (size_ >= capacity_) {
      ++overflow_count_;
      return Status::kCapacityExceeded;
    }
    data_[size_++] = value;
    return Status::kOk;
  }
  // Appends a default value and returns it, or nullptr (and counts) when full.
  T* emplace_default() {
    if (size_ >= capacity_) {
      ++overflow_count_;
      return nullptr;
    }
    data_[size_] = T();
    return &data_[size_++];
  }
  void pop_back() {
    if (size_ > 0) --size_;
  }
  // Shrinks to n elements (n > size() is an error and changes nothing).
  Status resize_down(std::size_t n) {
    if (n > size_) return Status::kOutOfRange;
    size_ = n;
    return Status::kOk;
  }
  Status assign(Span<const T> values) {
    clear();
    for (const T& v : values) {
      if (push_back(v) != Status::kOk) return Status::kCapacityExceeded;
    }
    return Status::kOk;
  }
  Span<T> span() { return Span<T>(data_, size_); }
  Span<const T> span() const { return Span<const T>(data_, size_); }

 protected:
  VectorRef(T* data, std::size_t capacity) : data_(data), capacity_(capacity) {}
  ~VectorRef() = default;
  void copy_from(const VectorRef& other) {
    size_ = other.size_ < capacity_ ? other.size_ : capacity_;
    overflow_count_ = other.overflow_count_ + (other.size_ > capacity_ ? 1u : 0u);
    for (std::size_t i = 0; i < size_; ++i) data_[i] = other.data_[i];
  }

 private:
  T* data_;
  std::size_t capacity_;
  std::size_t size_ = 0;
  std::uint32_t overflow_count_ = 0;
};

template <typename T, std::size_t N>
class StaticVector : public VectorRef<T> {
  static_assert(N > 0, "StaticVector needs a positive capacity");

 public:
  static constexpr std::size_t kCapacity = N;
  StaticVector() : VectorRef<T>(storage_, N) {}
  StaticVector(const StaticVector& other) : VectorRef<T>(storage_, N) { this->copy_from(other); }
  StaticVector& operator=(const StaticVector& other) {
    if (this != &other) this->copy_from(other);
    return *this;
  }

 private:
  T storage_[N];
};

}  // namespace hybridloc
