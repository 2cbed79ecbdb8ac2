#pragma once
// Fixed-size vectors for data that crosses the HAL.
//
// Eigen 3.4's fixed-size `Matrix` has a user-provided copy constructor and so is not trivially
// copyable; the HAL promises trivially copyable types (they are memcpy'd into rings and packets).
// `Vec<N>` therefore stores a plain array and hands out `Eigen::Map` views, so callers still
// write Eigen expressions without a copy.
#include <Eigen/Core>

#include <cstddef>

namespace juggler::hal {

template <int N>
struct Vec {
  using Eig = Eigen::Matrix<double, N, 1>;
  double v[N];

  [[nodiscard]] Eigen::Map<Eig> map() noexcept { return Eigen::Map<Eig>(v); }
  [[nodiscard]] Eigen::Map<const Eig> map() const noexcept { return Eigen::Map<const Eig>(v); }
  [[nodiscard]] Eig eig() const noexcept { return map(); }

  template <typename Derived>
  static Vec from(const Eigen::MatrixBase<Derived>& e) noexcept {
    Vec out;
    out.map() = e;
    return out;
  }
  static Vec zero() noexcept {
    Vec out;
    out.map().setZero();
    return out;
  }

  double& operator[](std::size_t i) noexcept { return v[i]; }
  double operator[](std::size_t i) const noexcept { return v[i]; }
};

inline constexpr int kJoints = 7;
using Vec3 = Vec<3>;
using Vec7 = Vec<kJoints>;

}  // namespace juggler::hal
