#pragma once
// The vector type. The stages (solver/, sph/operators, ppe/assembly) use only the operations
// below, so a 3D version replaces this file and the few others docs/code-layout.md lists.
#include <algorithm>
#include <cmath>

namespace isph {

// A 2D vector in the vertical plane (x horizontal, y up).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  // Every component s.
  static constexpr Vec2 all(double s) { return {s, s}; }
  constexpr bool operator==(const Vec2&) const = default;

  constexpr Vec2& operator+=(Vec2 o) {
    x += o.x;
    y += o.y;
    return *this;
  }
  constexpr Vec2& operator-=(Vec2 o) {
    x -= o.x;
    y -= o.y;
    return *this;
  }
  constexpr Vec2& operator*=(double s) {
    x *= s;
    y *= s;
    return *this;
  }
};

constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2 operator-(Vec2 a) { return {-a.x, -a.y}; }
constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
constexpr Vec2 operator*(Vec2 a, double s) { return {s * a.x, s * a.y}; }
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
constexpr double norm2(Vec2 a) { return dot(a, a); }
inline double norm(Vec2 a) { return std::sqrt(norm2(a)); }
// Componentwise.
constexpr Vec2 min(Vec2 a, Vec2 b) { return {std::min(a.x, b.x), std::min(a.y, b.y)}; }
constexpr Vec2 max(Vec2 a, Vec2 b) { return {std::max(a.x, b.x), std::max(a.y, b.y)}; }
inline bool is_finite(Vec2 a) { return std::isfinite(a.x) && std::isfinite(a.y); }
// lo <= a <= hi in every component.
constexpr bool in_box(Vec2 a, Vec2 lo, Vec2 hi) {
  return a.x >= lo.x && a.y >= lo.y && a.x <= hi.x && a.y <= hi.y;
}
// Normal obtained by turning a counter-clockwise by 90 degrees.
constexpr Vec2 left_normal(Vec2 a) { return {-a.y, a.x}; }

}  // namespace isph
