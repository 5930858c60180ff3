// Result<T>: a value or the Status that explains why there is none.
#pragma once

#include <utility>

#include "hybridloc/base/status.h"

namespace hybridloc {

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(const T& value) : value_(value), status_(Status::kOk) {}        // NOLINT: implicit by design
  Result(T&& value) : value_(std::move(value)), status_(Status::kOk) {}  // NOLINT
  Result(Status status) : value_(), status_(status) {}                   // NOLINT: implicit by design

  bool ok() const { return status_ == Status::kOk; }
  Status status() const { return status_; }
  // Only meaningful when ok(); otherwise the default-constructed T.
  const T& value() const { return value_; }
  T& value() { return value_; }
  const T* operator->() const { return &value_; }
  T* operator->() { return &value_; }

 private:
  T value_;
  Status status_;
};

}  // namespace hybridloc
