# %% [markdown]
# # A rodperc campaign in pandas
#
# Notebook-style example (plain Python; `# %%` cells run in Jupyter, VS Code or Spyder):
#
#     python3 docs/example_notebook.py [STORE] [--R R] [--Lstar L] [--out DIR]
#
# STORE defaults to the demo store `out/demo/campaign.h5` (`scripts/demo.sh` makes it; run
# `rodperc index STORE` first for the last cell). The package is `analysis/rodperc`: this
# script finds it next to itself; elsewhere set PYTHONPATH=/path/to/rodperc/analysis or
# `pip install -e /path/to/rodperc/analysis` (README.md, "Analysis in Python").

# %%
import argparse
import os
import sys

import matplotlib

matplotlib.use(os.environ.get("MPLBACKEND", "Agg"))
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "analysis"))
import rodperc  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("store", nargs="?", default=os.path.join(here, "..", "out", "demo", "campaign.h5"))
ap.add_argument("--R", type=float, help="size ratio (default: the R of the most tasks)")
ap.add_argument("--Lstar", type=float, help="L* (default: the shortest at that R)")
ap.add_argument("--out", default=".", help="folder for the PNG files")
args = ap.parse_args()

# %% [markdown]
# ## Open the store: one table per level

# %%
store = rodperc.open_store(args.store)
tasks = store.tasks()      # one row per task: inputs, geometry, state, trapped/arrested/caged
rods = store.rods()        # one row per rod: trap and arrest fields
print(store)
print(tasks.groupby(["R", "Lstar"])[["n_rods", "trapped", "arrested", "caged"]].sum())

# %% [markdown]
# ## Choose an (R, L*)

# %%
done = tasks[tasks.state == "done"]
R = args.R if args.R is not None else float(done.R.value_counts().idxmax())
at_R = done[np.isclose(done.R, R)]
Lstar = args.Lstar if args.Lstar is not None else float(at_R.Lstar.min())
sel = at_R[np.isclose(at_R.Lstar, Lstar)]
if sel.empty:
    sys.exit("no finished task at R = %g, L* = %g in %s" % (R, Lstar, args.store))
print("R = %g, L* = %g: %d tasks, %d rods" % (R, Lstar, len(sel), sel.n_rods.sum()))

# %% [markdown]
# ## z_bar(t): the mean height of the rods

# %%
traj = store.trajectories(sel)           # long form: task_row, rod, t_T, z_d_L, theta_deg, vz_V, ...
zbar = traj.groupby("t_T").z_d_L.mean()
fig, ax = plt.subplots(figsize=(4.5, 3.2))
ax.plot(zbar.index, zbar.values)
ax.axhline(0, color="0.6", lw=0.8)
ax.set_xlabel("t [T]")
ax.set_ylabel(r"$\bar z$ [$d_L$]")
ax.set_title("R = %g, L* = %g (%d rods)" % (R, Lstar, sel.n_rods.sum()))
fig.tight_layout()
fig.savefig(os.path.join(args.out, "example_zbar.png"))

# %% [markdown]
# ## Trapped (and arrested) fraction above a depth

# %%
r = rods[rods.task_row.isin(sel.task_row) & rods.has_result]
depth = np.linspace(0, max(1.0, float(np.nanmax(r.final_z_d_L.abs()))), 200)
trapped = [(r.trapped.astype(bool) & (r.trap_depth_d_L <= h)).mean() for h in depth]
arrested = [(r.arrested.astype(bool) & (r.arrest_depth_d_L <= h)).mean() for h in depth]
fig, ax = plt.subplots(figsize=(4.5, 3.2))
ax.plot(depth, trapped, label="trapped")
ax.plot(depth, arrested, "--", label="arrested (trapped or caged)")
ax.set_xlabel(r"depth $-z$ [$d_L$]")
ax.set_ylabel("fraction of rods")
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(args.out, "example_trapped_fraction.png"))
print("trapped fraction %.3f, arrested fraction %.3f" % (r.trapped.mean(), r.arrested.mean()))

# %% [markdown]
# ## The index row of this (R, L*) (`rodperc index STORE`)

# %%
if store.index_tables():
    groups = store.index("groups")
    row = groups[np.isclose(groups.R, R) & np.isclose(groups.Lstar, Lstar)]
    print("index row (R = %g, L* = %g):" % (R, Lstar))
    with np.printoptions(precision=4):
        print(row.T.to_string(header=False))
else:
    print("no /index in %s: run `rodperc index %s`" % (args.store, args.store))
store.close()
