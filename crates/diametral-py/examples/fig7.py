"""Fig. 7 of the paper ("Simulation 1: motion trajectories") from Python.

A notebook-style script (cells marked with ``# %%``): run the paper's Simulation 1
(preset ``paper-sim1``) and plot the motion trajectories and the switching sequence:
the centre's height and forward position, the leg angles theta and beta, and the rear
protrusion r1, against time, with the events marked. Needs matplotlib for the figure
(without it, the script prints the verdict and the numbers it would plot).

    python examples/fig7.py [OUT.png]
"""

# %% Run the paper's Simulation 1
import sys

import numpy as np

import diametral

run = diametral.simulate(diametral.preset("paper-sim1"))
tr = run.trajectory
print(f"paper-sim1: feasible = {run.feasible}; {run.outcome['status']}: {run.outcome['reason']}")
print(f"{len(tr['t_s'])} samples over {tr['t_s'][-1]:.4f} s")

# %% The events (the switching sequence)
is_event = tr["event"] != ""
for t, e in zip(tr["t_s"][is_event], tr["event"][is_event]):
    print(f"  t = {t:8.4f} s  {e}")

# %% Plot
try:
    import matplotlib

    if len(sys.argv) > 1:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed (pip install matplotlib): no figure")
    sys.exit(0)

t = tr["t_s"]
fig, axes = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
axes[0].plot(t, tr["center_y_m"], label="y_c (height)")
axes[0].plot(t, tr["center_z_m"], label="z_c (forward)")
axes[0].set_ylabel("m")
axes[1].plot(t, tr["theta_deg"], label="theta")
axes[1].plot(t, tr["beta_deg"], label="beta")
axes[1].set_ylabel("deg")
axes[2].plot(t, tr["theta_rate_dps"], label="theta-dot")
axes[2].plot(t, tr["beta_rate_dps"], label="beta-dot")
axes[2].set_ylabel("deg/s")
axes[3].plot(t, tr["r1_m"], label="r1")
axes[3].plot(t, tr["r2_m"], label="r2")
axes[3].set_ylabel("m")
axes[3].set_xlabel("t [s]")
phase2 = tr["phase"] == 2
for ax in axes:
    ax.fill_between(t, 0, 1, where=phase2, transform=ax.get_xaxis_transform(),
                    color="0.9", step="post", label="_Phase II")
    for te in np.unique(t[is_event]):
        ax.axvline(te, color="0.6", lw=0.6, ls=":")
    ax.legend(loc="best", fontsize=8)
axes[0].set_title("Simulation 1: motion trajectories (Phase II shaded; events dotted)")
fig.tight_layout()
if len(sys.argv) > 1:
    fig.savefig(sys.argv[1], dpi=120)
    print(f"wrote {sys.argv[1]}")
else:
    plt.show()
