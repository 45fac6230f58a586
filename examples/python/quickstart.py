"""Fig. responseOpt of the paper: the spacing errors z_0 - z_i of all vehicles of the optimized
platoon (N = 250, a = 2, gx = 6.2, gv = 10, rho_x = 0.5, rho_v = 0.4) after the leader starts
moving with unit velocity (eq. initCond).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/quickstart.py [responseOpt.png]
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import platoon  # noqa: E402


def main(path="responseOpt.png"):
    r = platoon.simulate(n=250, friction=2, gx=6.2, gv=10, rho_x=0.5, rho_v=0.4, t_end=2500,
                         dt=1)
    t, e = r["t"], r["e"]  # e[k, i]: z_0 - z_i at t[k], one column per vehicle 0..N
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colors = plt.cm.viridis(r["vehicles"][1:] / r["vehicles"][-1])
    for column, color in zip(range(1, e.shape[1]), colors):
        ax.plot(t, e[:, column], color=color, linewidth=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("z_0 - z_i [m]")
    ax.set_title(f"Fig. responseOpt: N = {r['parameters']['n']}, {r['status']}, "
                 f"{r['solver']['steps']} steps ({r['solver']['integrator']})")
    fig.colorbar(plt.cm.ScalarMappable(norm=plt.Normalize(1, r["vehicles"][-1]),
                                       cmap="viridis"), ax=ax, label="vehicle i")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"wrote {path}: max |z_0 - z_N| = {abs(e[:, -1]).max():.4g} m")


if __name__ == "__main__":
    main(*sys.argv[1:2])
