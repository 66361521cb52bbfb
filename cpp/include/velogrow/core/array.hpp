#pragma once
// A growable contiguous array whose storage is reference counted, so views
// handed out to Python stay valid (though stale) after the surface grows.
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <type_traits>

namespace velogrow {

template <class T> class Array {
  static_assert(std::is_trivially_copyable_v<T>);

public:
  Array() = default;
  explicit Array(std::size_t n) { resize(n); }
  Array(std::size_t n, const T &value) { resize(n, value); }
  Array(const Array &o) { copy_from(o); }
  Array &operator=(const Array &o) {
    if (this != &o)
      copy_from(o);
    return *this;
  }
  Array(Array &&) noexcept = default;
  Array &operator=(Array &&) noexcept = default;

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T *data() { return data_.get(); }
  const T *data() const { return data_.get(); }
  T &operator[](std::size_t i) { return data_[i]; }
  const T &operator[](std::size_t i) const { return data_[i]; }
  T *begin() { return data(); }
  T *end() { return data() + size_; }
  const T *begin() const { return data(); }
  const T *end() const { return data() + size_; }
  T &back() { return data_[size_ - 1]; }

  /// The shared storage, for zero-copy views that keep the block alive.
  const std::shared_ptr<T[]> &storage() const { return data_; }

  void reserve(std::size_t cap) {
    if (cap <= cap_)
      return;
    std::shared_ptr<T[]> fresh(new T[cap]);
    if (size_)
      std::memcpy(fresh.get(), data_.get(), size_ * sizeof(T));
    data_ = std::move(fresh);
    cap_ = cap;
  }
  void resize(std::size_t n) {
    if (n > cap_)
      reserve(std::max(n, cap_ + cap_ / 2));
    size_ = n;
  }
  void resize(std::size_t n, const T &value) {
    const std::size_t old = size_;
    resize(n);
    if (n > old)
      std::fill(data() + old, data() + n, value);
  }
  void push_back(const T &v) {
    if (size_ == cap_)
      reserve(std::max<std::size_t>(16, cap_ * 2));
    data_[size_++] = v;
  }
  void clear() { size_ = 0; }
  /// Detach from views: the next write goes to a private block.
  void assign(const T *src, std::size_t n) {
    std::shared_ptr<T[]> fresh(new T[std::max<std::size_t>(n, 1)]);
    if (n)
      std::memcpy(fresh.get(), src, n * sizeof(T));
    data_ = std::move(fresh);
    size_ = n;
    cap_ = std::max<std::size_t>(n, 1);
  }

private:
  void copy_from(const Array &o) { assign(o.data(), o.size()); }
  std::shared_ptr<T[]> data_;
  std::size_t size_ = 0;
  std::size_t cap_ = 0;
};

} // namespace velogrow
