#include "platoon/model/family.h"

#include <algorithm>

#include "platoon/common/validation.h"

namespace platoon {

GapWeights StencilRow(std::int64_t n, std::int64_t i, double rho, int look_ahead,
                      const std::vector<double>& weights, double leader) {
  GapWeights g;
  const bool tail = i == n;
  const double c = tail ? 1.0 : 1.0 - rho;
  const int used = static_cast<int>(std::min<std::int64_t>(look_ahead, i));
  double sum = 0.0, moment = 0.0;
  for (int k = 1; k <= used; ++k) {
    const double w = weights.empty() ? 1.0 : weights[static_cast<std::size_t>(k - 1)];
    g.pred[static_cast<std::size_t>(k - 1)] = w * c;
    sum += w;
    moment += k * (w * c);
  }
  g.rear = tail ? 0.0 : rho;
  g.leader = leader;
  // (S - 1) c + (1 + W): exactly 1 + W for the paper's single unit weight (the zero row sum).
  g.self = tail ? sum + leader : (sum - 1.0) * c + (1.0 + leader);
  g.self_moment = moment + leader * static_cast<double>(i);
  return g;
}

FamilyModel::FamilyModel(const PlatoonParams& params) : params_(params) {
  params_.Validate();
  if (params_.topology != Topology::kPath) {
    ThrowInvalid("topology", "\"circular\"", "the model family is defined on the path");
  }
  delayed_ = params_.delayed();
}

FamilyRow FamilyModel::Row(std::int64_t i) const {
  const VehicleParams v = params_.Vehicle(i);
  const double h = params_.headway;
  const GapWeights x = StencilRow(params_.n, i, v.rho_x, params_.look_ahead,
                                  params_.look_ahead_weights, params_.leader_coupling);
  const GapWeights w = StencilRow(params_.n, i, v.rho_v, params_.look_ahead,
                                  params_.look_ahead_weights, params_.leader_coupling);
  FamilyRow r;
  r.sensing = v.sensing_delay;
  r.comm = v.comm_delay;
  r.actuation = v.actuation_delay;
  if (params_.order == 3) {
    if (params_.plant == Plant::kLag) {
      r.p = r.q = 1.0 / v.tau;
    } else {
      r.p = v.friction;
      r.q = 1.0;
    }
  }
  const auto add = [&r](std::int64_t j, double z, double vel, double a) {
    r.terms[static_cast<std::size_t>(r.count++)] = {j, z, vel, a};
  };
  for (std::int64_t k = 1; k <= std::min<std::int64_t>(params_.look_ahead, i); ++k) {
    const auto s = static_cast<std::size_t>(k - 1);
    add(i - k, v.gx * x.pred[s], v.gv * w.pred[s], 0.0);
  }
  // The own vehicle: gaps, and the headway's k h v_i in g_ik and k h acc_i in r_ik.
  add(i, -(v.gx * x.self), -(v.gv * w.self) - h * (v.gx * x.self_moment),
      -h * (v.gv * w.self_moment));
  if (i < params_.n) {
    // -gx rho_x g'_i - gv rho_v r'_i: the follower's z, and its h v_{i+1}, h acc_{i+1}.
    add(i + 1, v.gx * x.rear, v.gv * w.rear + h * (v.gx * x.rear), h * (v.gv * w.rear));
  }
  if (params_.leader_coupling != 0.0) add(0, v.gx * x.leader, v.gv * w.leader, 0.0);
  return r;
}

void FamilyModel::CacheRows() {
  rows_.clear();
  rows_.reserve(static_cast<std::size_t>(params_.n));
  for (std::int64_t i = 1; i <= params_.n; ++i) rows_.push_back(Row(i));
}

void FamilyModel::Evaluate(const double* y, double* dydt, const Leader& leader) const {
  if (delayed_) {
    ThrowInvalid("delays", params_.max_delay(),
                 "the right-hand side at one instant holds no delay: a delayed platoon needs its "
                 "history (a delay equation)");
  }
  const std::int64_t n = params_.n;
  const std::int64_t m = n + 1;
  const int order = params_.order;
  const double* z = y;
  const double* v = y + m;
  const double* a = order == 3 ? y + 2 * m : nullptr;
  const double* u = params_.feedforward ? y + 3 * m : nullptr;
  double* top = dydt + (order - 1) * m;
  for (std::int64_t i = 1; i <= n; ++i) {
    dydt[i] = v[i];
    if (order == 3) dydt[m + i] = a[i];
  }
  const double h = params_.headway;
  FamilyRow formed;
  for (std::int64_t i = 1; i <= n; ++i) {
    const FamilyRow& r =
        rows_.empty() ? (formed = Row(i)) : rows_[static_cast<std::size_t>(i - 1)];
    double fb = 0.0;
    for (int t = 0; t < r.count; ++t) {
      const StencilTerm& k = r.terms[static_cast<std::size_t>(t)];
      if (k.j == 0) {
        fb += k.z * leader.z + k.v * leader.v + k.a * leader.a;
      } else {
        const auto j = static_cast<std::size_t>(k.j);
        fb += k.z * z[j] + k.v * v[j] + (a ? k.a * a[j] : 0.0);
      }
    }
    if (order == 2) {
      top[i] = fb;
    } else if (!u) {
      top[i] = -r.p * a[i] + r.q * fb;
    } else {
      const double f = i == 1 ? leader.a : u[i - 1];
      top[i] = -r.p * a[i] + r.q * u[i];
      dydt[3 * m + i] = (-u[i] + fb + f) / h;
    }
  }
}

}  // namespace platoon
