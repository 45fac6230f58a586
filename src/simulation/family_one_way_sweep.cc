// The family stepper's solves on a one-way path as one forward sweep (family_one_way_sweep.h).

#include "family_one_way_sweep.h"

#include <cmath>
#include <type_traits>

namespace platoon::rational_detail {

bool OneWayRows(const FamilyModel& model) {
  for (std::int64_t i = 1; i <= model.n(); ++i) {
    const FamilyRow r = model.Row(i);
    for (int t = 0; t < r.count; ++t) {
      const StencilTerm& term = r.terms[static_cast<std::size_t>(t)];
      if (term.j > i && (term.z != 0.0 || term.v != 0.0 || term.a != 0.0)) return false;
    }
  }
  return true;
}

OneWaySweep::OneWaySweep(const FamilyModel& model)
    : n_(model.n()),
      m_(model.n() + 1),
      look_(model.params().look_ahead),
      kind_(model.params().order == 2 ? Kind::kOrder2
            : model.feedforward()     ? Kind::kFeedforward
                                      : Kind::kOrder3),
      headway_(model.headway()),
      rows_(static_cast<std::size_t>(m_)),
      factors_(static_cast<std::size_t>(m_)) {
  const bool third = model.params().order == 3;
  for (std::int64_t i = 1; i <= n_; ++i) {
    const FamilyRow r = model.Row(i);
    Row& row = rows_[static_cast<std::size_t>(i)];
    row.p = r.p;
    row.q = r.q;
    for (int t = 0; t < r.count; ++t) {
      const StencilTerm& term = r.terms[static_cast<std::size_t>(t)];
      Coefficients* to = nullptr;
      if (term.j == 0) {
        to = &row.leader;
      } else if (term.j == i) {
        to = &row.self;
      } else if (term.j < i) {
        to = &row.pred[static_cast<std::size_t>(i - term.j - 1)];
      } else {
        continue;  // a one-way row's zero term on the follower behind
      }
      to->z += term.z;
      to->v += term.v;
      if (third) to->a += term.a;
    }
    // Row 1's feedforward F_0 is the leader's acceleration: e_1 C_a in the sweep.
    if (kind_ == Kind::kFeedforward && i == 1) row.leader.a += 1.0;
    if (i > 1 && (row.leader.z != 0.0 || row.leader.v != 0.0 || row.leader.a != 0.0)) {
      leader_terms_ = true;
    }
  }
}

bool OneWaySweep::Factor(double s, std::int64_t hi) {
  s_ = s;
  hi_ = hi;
  // Vehicle j's chain: z_j = b_z + k_z w_j, v_j = b_v + k_v w_j, a_j = b_a + k_a w_j.
  const auto chain = [&](std::int64_t j) {
    const Row& row = rows_[static_cast<std::size_t>(j)];
    switch (kind_) {
      case Kind::kOrder2:
        return Coefficients{s, 1.0, 0.0};
      case Kind::kOrder3:
        return Coefficients{s * s, s, 1.0};
      case Kind::kFeedforward:
        break;
    }
    const double ka = s * row.q / (1.0 + s * row.p);
    return Coefficients{s * s * ka, s * ka, ka};
  };
  const auto dot = [](const Coefficients& c, const Coefficients& k) {
    return c.z * k.z + c.v * k.v + c.a * k.a;
  };
  const auto scaled = [](double e, const Coefficients& c) {
    return Coefficients{e * c.z, e * c.v, e * c.a};
  };
  for (std::int64_t i = 1; i <= hi; ++i) {
    const Row& row = rows_[static_cast<std::size_t>(i)];
    Factors& f = factors_[static_cast<std::size_t>(i)];
    double diag = 1.0, g = s;
    if (kind_ == Kind::kOrder3) {
      diag = 1.0 + s * row.p;
      g = s * row.q;
    } else if (kind_ == Kind::kFeedforward) {
      diag = 1.0 + s / headway_;
      g = s / headway_;
      f.inv = 1.0 / (1.0 + s * row.p);
      f.ka = s * row.q * f.inv;
    }
    const double pivot = diag - g * dot(row.self, chain(i));
    if (!(std::abs(pivot) > 0.0) || !std::isfinite(pivot)) return false;
    f.t = 1.0 / pivot;
    f.e = g * f.t;
    f.self = scaled(f.e, row.self);
    f.leader = scaled(f.e, row.leader);
    for (int k = 1; k <= 3; ++k) {
      const auto uk = static_cast<std::size_t>(k - 1);
      f.pred[uk] = scaled(f.e, row.pred[uk]);
      f.l[uk] = i - k >= 1 ? f.e * dot(row.pred[uk], chain(i - k)) : 0.0;
    }
    if (kind_ == Kind::kFeedforward && i >= 2) f.l[0] += f.e;  // g_i w_{i-1}, scaled
  }
  return true;
}

template <OneWaySweep::Kind kKind, int kLook>
void OneWaySweep::Sweep(const double* __restrict prev, double* __restrict cur, Drive c) const {
  constexpr bool kFf = kKind == Kind::kFeedforward;
  const std::int64_t m = m_, hi = hi_;
  const double s = s_;
  const double* __restrict rz = prev;
  const double* __restrict rv = prev + m;
  const double* __restrict ra = prev + 2 * m;  // order 3
  const double* __restrict top = prev + (kKind == Kind::kOrder2 ? m : kFf ? 3 * m : 2 * m);
  double* __restrict z = cur;
  double* __restrict v = cur + m;
  double* __restrict a = cur + 2 * m;  // order 3
  double* __restrict w = cur + (kKind == Kind::kOrder2 ? m : kFf ? 3 * m : 2 * m);
  // c . b for a row's coefficients c and a vehicle's bases b (b_a = 0 but with feedforward,
  // b_v = 0 for order 2).
  const auto dot = [](const Coefficients& k, const Coefficients& b) __attribute__((always_inline)) {
    if constexpr (kKind == Kind::kOrder2) return k.z * b.z;
    if constexpr (kKind == Kind::kOrder3) return k.z * b.z + k.v * b.v;
    return k.z * b.z + k.v * b.v + k.a * b.a;
  };
  const bool leader_terms = leader_terms_;
  const Coefficients drive{c.z, c.v, c.a};
  // The bases and unknowns of vehicles i - 1 .. i - kLook (zero before vehicle 1, where the
  // rows' coefficients are zero).
  std::array<Coefficients, kLook> hb{};
  std::array<double, kLook> hw{};
  const Factors* __restrict factors = factors_.data();
  for (std::int64_t i = 1; i <= hi; ++i) {
    const Factors& f = factors[i];
    Coefficients b;
    if constexpr (kKind == Kind::kOrder2) {
      b.z = rz[i];
    } else if constexpr (kKind == Kind::kOrder3) {
      b.v = rv[i];
      b.z = rz[i] + s * b.v;
    } else {
      b.a = ra[i] * f.inv;
      b.v = rv[i] + s * b.a;
      b.z = rz[i] + s * b.v;
    }
    double x = f.t * top[i] + dot(f.self, b);
    for (std::size_t k = 0; k < kLook; ++k) x += dot(f.pred[k], hb[k]);
    if (leader_terms || i == 1) {
      x += f.leader.z * drive.z + f.leader.v * drive.v + f.leader.a * drive.a;
    }
    // The serial chain: w_{i-1}'s term last.
    for (std::size_t k = kLook - 1; k >= 1; --k) x += f.l[k] * hw[k];
    const double wi = x + f.l[0] * hw[0];
    w[i] = wi;
    if constexpr (kKind == Kind::kOrder2) {
      z[i] = rz[i] + s * wi;
    } else {
      const double ai = kFf ? b.a + f.ka * wi : wi;
      const double vi = rv[i] + s * ai;
      if constexpr (kFf) a[i] = ai;
      v[i] = vi;
      z[i] = rz[i] + s * vi;
    }
    for (std::size_t k = kLook - 1; k >= 1; --k) {
      hb[k] = hb[k - 1];
      hw[k] = hw[k - 1];
    }
    hb[0] = b;
    hw[0] = wi;
  }
}

template <OneWaySweep::Kind kKind, int kLook>
void OneWaySweep::ApplyRows(const double* __restrict y, double* __restrict f, Drive c,
                            std::int64_t hi) const {
  constexpr bool kFf = kKind == Kind::kFeedforward;
  const std::int64_t m = m_;
  const double* __restrict z = y;
  const double* __restrict v = y + m;
  const double* __restrict a = y + 2 * m;  // order 3
  const double* __restrict u = y + 3 * m;  // feedforward
  const double inv_h = kFf ? 1.0 / headway_ : 0.0;
  const auto dot = [](const Coefficients& k, const Coefficients& x) __attribute__((always_inline)) {
    if constexpr (kKind == Kind::kOrder2) return k.z * x.z + k.v * x.v;
    return k.z * x.z + k.v * x.v + k.a * x.a;
  };
  const bool leader_terms = leader_terms_;
  const Coefficients drive{c.z, c.v, c.a};
  std::array<Coefficients, kLook> hx{};  // vehicles i - 1 .. i - kLook (zero before vehicle 1)
  double u_ahead = 0.0;                  // U_{i-1} (feedforward; row 1's is in its leader term)
  const Row* __restrict rows = rows_.data();
  for (std::int64_t i = 1; i <= hi; ++i) {
    const Row& r = rows[i];
    Coefficients x;
    x.z = z[i];
    x.v = v[i];
    if constexpr (kKind != Kind::kOrder2) x.a = a[i];
    double fb = dot(r.self, x);
    for (std::size_t k = 0; k < kLook; ++k) fb += dot(r.pred[k], hx[k]);
    if (leader_terms || i == 1) {
      fb += r.leader.z * drive.z + r.leader.v * drive.v + r.leader.a * drive.a;
    }
    f[i] = x.v;
    if constexpr (kKind == Kind::kOrder2) {
      f[m + i] = fb;
    } else if constexpr (kKind == Kind::kOrder3) {
      f[m + i] = x.a;
      f[2 * m + i] = -r.p * x.a + r.q * fb;
    } else {
      f[m + i] = x.a;
      f[2 * m + i] = -r.p * x.a + r.q * u[i];
      f[3 * m + i] = (-u[i] + fb + u_ahead) * inv_h;
      u_ahead = u[i];
    }
    for (std::size_t k = kLook - 1; k >= 1; --k) hx[k] = hx[k - 1];
    hx[0] = x;
  }
}

template <class Fn>
void OneWaySweep::Dispatch(Fn&& fn) const {
  const auto look = [&](auto kind) {
    switch (look_) {
      case 1:
        return fn(kind, std::integral_constant<int, 1>{});
      case 2:
        return fn(kind, std::integral_constant<int, 2>{});
      default:
        return fn(kind, std::integral_constant<int, 3>{});
    }
  };
  switch (kind_) {
    case Kind::kOrder2:
      return look(std::integral_constant<Kind, Kind::kOrder2>{});
    case Kind::kOrder3:
      return look(std::integral_constant<Kind, Kind::kOrder3>{});
    case Kind::kFeedforward:
      return look(std::integral_constant<Kind, Kind::kFeedforward>{});
  }
}

void OneWaySweep::Solve(const double* prev, double* cur, Drive leader) const {
  Dispatch([&](auto kind, auto look) {
    Sweep<decltype(kind)::value, decltype(look)::value>(prev, cur, leader);
  });
}

void OneWaySweep::Apply(const double* y, double* f, Drive leader, std::int64_t hi) const {
  Dispatch([&](auto kind, auto look) {
    ApplyRows<decltype(kind)::value, decltype(look)::value>(y, f, leader, hi);
  });
}

}  // namespace platoon::rational_detail
