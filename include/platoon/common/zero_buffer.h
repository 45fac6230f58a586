#pragma once
// A zero-filled array of doubles from calloc, whose pages the kernel maps on first touch: a
// buffer for the state of 10^6 vehicles costs memory and time only where it is written (the
// active window of simulation/active_window.h), where a std::vector would write every entry.

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

namespace platoon {

class ZeroBuffer {
 public:
  ZeroBuffer() = default;
  explicit ZeroBuffer(std::size_t n) { Reset(n); }
  // n zeros (the old contents are dropped).
  void Reset(std::size_t n) {
    p_.reset(static_cast<double*>(std::calloc(n > 0 ? n : 1, sizeof(double))));
    if (p_ == nullptr) throw std::bad_alloc();
    n_ = n;
  }
  double* data() { return p_.get(); }
  const double* data() const { return p_.get(); }
  std::size_t size() const { return n_; }
  double& operator[](std::size_t k) { return p_.get()[k]; }
  double operator[](std::size_t k) const { return p_.get()[k]; }
  void swap(ZeroBuffer& other) noexcept {
    std::swap(n_, other.n_);
    p_.swap(other.p_);
  }

 private:
  struct Free {
    void operator()(double* p) const { std::free(p); }
  };
  std::size_t n_ = 0;
  std::unique_ptr<double, Free> p_;
};

}  // namespace platoon
