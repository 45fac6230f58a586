"""The total absolute error E (eq. totalAbsError) of the leader step against the friction a,
as in Fig. sensitivityToFric, at a smaller size: a in 1.6:2.8 (7 points), N = 100, with the
paper's gains and asymmetries. The critical friction of Theorem stability-3rd-order is marked.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/friction_sweep.py [friction.png]
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import platoon  # noqa: E402


def main(path="friction_sweep.png"):
    r = platoon.sweep(param="friction", values="1.6:2.8:7", n=100,
                      metrics="total_abs_error,predicted_total_abs_error,stable")
    critical = platoon.stability(n=100)["critical_friction"]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(r["friction"], r["total_abs_error"], "o-", label="E, simulated")
    ax.plot(r["friction"], r["predicted_total_abs_error"], "--", label="eq. totalErrEst")
    ax.axvline(critical, color="gray", linestyle=":", label=f"critical friction {critical:.4g}")
    ax.set_xlabel("friction a [1/s]")
    ax.set_ylabel("E [m s]")
    ax.set_title(f"E(a), N = 100 ({r['computed']} points on {r['workers']} threads)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
