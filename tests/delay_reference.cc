#include "delay_reference.h"

#include <stdexcept>

namespace platoon::testing {
namespace {

// A signal: a linear combination of the leader's (z_0, z_0', z_0'') and the followers' states,
// each part taken at its own delay.
struct Signal {
  std::map<double, Eigen::RowVectorXd> parts;
  Eigen::Index width = 0;

  Signal& Add(const Signal& o, double scale) {
    for (const auto& [tau, row] : o.parts) {
      auto [it, fresh] = parts.try_emplace(tau, Eigen::RowVectorXd::Zero(width));
      it->second += scale * row;
    }
    return *this;
  }
  Signal Shift(double delay) const {
    Signal out{{}, width};
    for (const auto& [tau, row] : parts) out.parts[tau + delay] = row;
    return out;
  }
};

Signal operator+(Signal a, const Signal& b) { return a.Add(b, 1.0); }
Signal operator-(Signal a, const Signal& b) { return a.Add(b, -1.0); }
Signal operator*(double c, const Signal& a) {
  Signal out{{}, a.width};
  return out.Add(a, c);
}

}  // namespace

DelayedFamilyReference::DelayedFamilyReference(const PlatoonParams& p)
    : params_(p), stride_(3 + (p.feedforward ? 1 : 0)) {
  if (p.topology != Topology::kPath) throw std::invalid_argument("path only");
  if (p.order == 2 && (p.headway != 0 || p.feedforward)) {
    throw std::invalid_argument("order 2 takes h = 0 without feedforward");
  }
  const std::int64_t n = p.n;
  const Eigen::Index width = 3 + size();
  const double h = p.headway;
  // Columns: 0..2 the leader's z_0, z_0', z_0''; then the followers' states.
  const auto unit = [&](Eigen::Index column, double delay) {
    Signal s{{}, width};
    s.parts[delay] = Eigen::RowVectorXd::Zero(width);
    s.parts[delay](column) = 1.0;
    return s;
  };
  const auto state = [&](std::int64_t j, int k, double delay) {
    return unit(j == 0 ? k : 3 + index(j, k), delay);
  };
  const auto Z = [&](std::int64_t j, double delay) { return state(j, 0, delay); };
  const auto V = [&](std::int64_t j, double delay) { return state(j, 1, delay); };
  // The own acceleration a_j (order 3; order 2 has h = 0 and never uses it).
  const auto Acc = [&](std::int64_t j, double delay) {
    return p.order == 3 || j == 0 ? state(j, 2, delay) : 0.0 * Z(j, delay);
  };
  // rows[r]: the right-hand side of the followers' state r.
  std::vector<Signal> rows(static_cast<std::size_t>(size()), Signal{{}, width});
  for (std::int64_t i = 1; i <= n; ++i) {
    const VehicleParams v = p.Vehicle(i);
    const double ts = v.sensing_delay, tc = v.comm_delay, phi = v.actuation_delay;
    const auto g = [&](std::int64_t k) { return Z(i - k, ts) - Z(i, 0) - (k * h) * V(i, 0); };
    const auto r = [&](std::int64_t k) { return V(i - k, ts) - V(i, 0) - (k * h) * Acc(i, 0); };
    const double cx = i < n ? 1.0 - v.rho_x : 1.0, cv = i < n ? 1.0 - v.rho_v : 1.0;
    Signal fb{{}, width};
    for (std::int64_t k = 1; k <= std::min<std::int64_t>(p.look_ahead, i); ++k) {
      const double w = p.look_ahead_weights.empty() ? 1.0 : p.look_ahead_weights[k - 1];
      fb.Add(v.gx * cx * g(k) + v.gv * cv * r(k), w);
    }
    if (i < n) {
      const Signal rear_g = Z(i, 0) - Z(i + 1, ts) - h * V(i + 1, ts);
      const Signal rear_r = V(i, 0) - V(i + 1, ts) - h * Acc(i + 1, ts);
      fb.Add(v.gx * v.rho_x * rear_g + v.gv * v.rho_v * rear_r, -1.0);
    }
    if (p.leader_coupling != 0) fb.Add(v.gx * g(i) + v.gv * r(i), p.leader_coupling);
    Signal input = fb.Shift(phi);  // U_i(t - phi) = fb_i(t - phi)
    if (p.feedforward) {
      const Signal f = i == 1 ? Acc(0, tc) : state(i - 1, 3, tc);
      rows[index(i, 3)] = (1.0 / h) * (fb - state(i, 3, 0) + f);
      input = state(i, 3, phi);
    }
    rows[index(i, 0)] = V(i, 0);
    if (p.order == 2) {
      rows[index(i, 1)] = input;
      continue;
    }
    rows[index(i, 1)] = Acc(i, 0);
    if (p.plant == Plant::kLag) {
      rows[index(i, 2)] = (1.0 / v.tau) * (input - Acc(i, 0));
    } else {
      rows[index(i, 2)] = input - v.friction * Acc(i, 0);
    }
  }
  for (Eigen::Index row = 0; row < size(); ++row) {
    for (const auto& [tau, coeffs] : rows[row].parts) {
      auto [ai, fa] = a_.try_emplace(tau, Eigen::MatrixXd::Zero(size(), size()));
      auto [bi, fbk] = b_.try_emplace(tau, Eigen::MatrixXd::Zero(size(), 3));
      ai->second.row(row) += coeffs.tail(size());
      bi->second.row(row) += coeffs.head(3);
    }
  }
}

Eigen::MatrixXcd DelayedFamilyReference::Characteristic(std::complex<double> s) const {
  Eigen::MatrixXcd m = s * Eigen::MatrixXcd::Identity(size(), size());
  for (const auto& [tau, a] : a_) m -= std::exp(-s * tau) * a.cast<std::complex<double>>();
  return m;
}

std::vector<std::complex<double>> DelayedFamilyReference::Transfer(std::complex<double> s) const {
  Eigen::VectorXcd rhs = Eigen::VectorXcd::Zero(size());
  const Eigen::Vector3cd u(1.0, s, s * s);  // Z_0 = 1 and its derivatives
  for (const auto& [tau, b] : b_) rhs += std::exp(-s * tau) * (b.cast<std::complex<double>>() * u);
  const Eigen::VectorXcd x = Characteristic(s).partialPivLu().solve(rhs);
  std::vector<std::complex<double>> out(static_cast<std::size_t>(params_.n));
  for (std::int64_t i = 1; i <= params_.n; ++i) out[i - 1] = x(index(i, 0));
  return out;
}

}  // namespace platoon::testing
