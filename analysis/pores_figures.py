"""Pore-network figures and the geometry-vs-DEM comparison (docs/PORES.md).

The pore network of each bed comes from `rodperc pores STORE --write` (the group
/beds/<id>/pores, docs/store_layout.md); the DEM side from the store's /index (`rodperc index`).
analysis/figures/pores.py registers the two figures below; scripts/pores_vs_dem.py prints the comparison table.
Python 3 with numpy, matplotlib and h5py only.
"""
import numpy as np

R_T = np.sqrt(3) / (2 - np.sqrt(3))  # 6.464: three touching spheres


def read_pores(store):
    """{bed_id: {name: value}} for every bed of the store with a complete pores group."""
    out = {}
    for bid in store.bed_ids():
        g = store.bed(bid)
        if "pores" not in g or "complete" not in g["pores"].attrs:
            continue
        p = g["pores"]
        d = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in p.attrs.items()}
        for k in p.keys():
            d[k] = p[k][()]
        out[bid] = d
    return out


def comparison(store):
    """Rows per R of the sphere groups (A = 1) of /index/groups: the DEM's trapped fraction and
    lambda beside the geometric prediction of the beds the tasks ran in (means over beds)."""
    P = read_pores(store)
    if not P:
        return None, P
    G = store.index.table("groups") if store.index else {}
    t = store.tasks
    rows = []
    if len(G.get("R", [])):
        for g in np.flatnonzero(np.isclose(G["A"], 1.0)):
            R = float(G["R"][g])
            task_rows = [int(x) for x in str(G["task_rows"][g]).split(";") if x]
            beds = sorted(set(str(t["bed_id"][r]) for r in task_rows))
            have = [b for b in beds if b in P]
            frac, lam = [], []
            for b in have:
                k = np.flatnonzero(np.isclose(P[b]["trap_R"], R))
                if len(k):
                    frac.append(float(P[b]["trap_stopped_fraction"][k[0]]))
                    lam.append(float(P[b]["trap_lambda_ml_d_L"][k[0]]))
            rperc = [float(P[b]["R_perc"]) for b in have]
            rows.append(dict(
                R=R, tasks=len(task_rows), task_rows=task_rows, rods=int(G["rods"][g]),
                # Arrested (detector-trapped or caged) is what stopped, the walk's counterpart;
                # older indexes have only the detector's trapped fraction.
                dem_frac=float(G["arrested_fraction"][g] if "arrested_fraction" in G else G["trapped_fraction"][g]),
                dem_frac_err=float(G["arrested_fraction_err"][g] if "arrested_fraction_err" in G
                                   else G["trapped_fraction_err"][g]),
                dem_trapped=float(G["trapped_fraction"][g]),
                dem_lambda=float(G["lambda_d_L"][g]), dem_lambda_err=float(G["lambda_err_d_L"][g]),
                dem_lambda_ml=float(G["lambda_ml_d_L"][g]),
                beds=len(have), R_perc_min=min(rperc) if rperc else np.nan,
                R_perc_max=max(rperc) if rperc else np.nan,
                walk_frac=float(np.mean(frac)) if frac else np.nan,
                walk_frac_sd=float(np.std(frac)) if frac else np.nan,
                walk_lambda=float(np.exp(np.mean(np.log(lam)))) if lam and np.all(np.isfinite(lam)) else np.inf,
                depth_cap=float(P[have[0]]["depth_cap_d_L"]) if have else np.nan))
    rows.sort(key=lambda r: r["R"])
    return rows, P


def register(figure, Unsupported):
    """Adds the figures to the registry of analysis/figures/ (figure: its decorator)."""
    import matplotlib.pyplot as plt

    def need(c):
        P = read_pores(c.s)
        if not P:
            raise Unsupported("no bed of the store has a pore network (run: rodperc pores %s --write)" % c.s.path)
        return P

    @figure("figP1_throat_sizes", "throat and pore size distributions of the beds, with R_t, R_p and R_perc")
    def fig_throats(c):
        P = need(c)
        t = np.concatenate([np.asarray(p["throat_diameters_d_L"]) for p in P.values()])
        q = np.concatenate([np.asarray(p["pore_diameters_d_L"]) for p in P.values()])
        rp = np.array([float(p["R_perc"]) for p in P.values()])
        fig, axes = plt.subplots(1, 2, figsize=(7.0, 3.0))
        ax = axes[0]
        bins = np.linspace(0, 0.8, 81)
        ax.hist(t, bins=bins, density=True, histtype="step", color="C0", label="throats")
        ax.hist(q, bins=bins, density=True, histtype="step", color="C1", label="pores")
        ax.axvline(1 / R_T, color="k", ls="-", lw=0.8, label=r"$d_\mathrm{L}/R_t$ (three touching)")
        ax.axvline(1 / c.R_p, color="k", ls=":", lw=0.8, label=r"$d_\mathrm{L}/R_p$")
        ax.axvspan(1 / rp.max(), 1 / rp.min(), color="C3", alpha=0.3, lw=0,
                   label=r"$d_\mathrm{max} = d_\mathrm{L}/R_\mathrm{perc}$")
        ax.set_xlabel(r"diameter $/d_\mathrm{L}$")
        ax.set_ylabel("probability density")
        ax.set_ylim(0, ax.get_ylim()[1] * 1.5)  # room for the legend above the histograms
        ax.legend(frameon=False, ncol=2, loc="upper center")
        ax = axes[1]
        # Cumulative fraction of throats that a sphere of size ratio R passes.
        Rs = np.linspace(1.5, 8, 300)
        ts = np.sort(t)
        ax.plot(Rs, 1 - np.searchsorted(ts, 1 / Rs) / len(ts), color="C0", label="throats wider than $d_\\mathrm{L}/R$")
        qs = np.sort(q)
        ax.plot(Rs, 1 - np.searchsorted(qs, 1 / Rs) / len(qs), color="C1", label="pores wider than $d_\\mathrm{L}/R$")
        ax.axvline(R_T, color="k", lw=0.8)
        ax.axvline(c.R_p, color="k", ls=":", lw=0.8)
        ax.axvspan(rp.min(), rp.max(), color="C3", alpha=0.3, lw=0)
        ax.text(R_T, 0.03, r" $R_t$", fontsize=7)
        ax.text(c.R_p, 0.03, r" $R_p$", fontsize=7)
        ax.text(rp.max(), 0.5, r" $R_\mathrm{perc}$", fontsize=7, color="C3")
        ax.set_xlabel(r"size ratio $R = d_\mathrm{L}/d_\mathrm{S}$")
        ax.set_ylabel("fraction")
        ax.legend(frameon=False, loc="center right")
        c.save(fig, "figP1_throat_sizes", [], "%d beds, %d throats, %d pores; R_perc %s to %s" % (
            len(P), len(t), len(q), "%.3f" % rp.min(), "%.3f" % rp.max()))

    @figure("figP2_trapping_predicted", "trapped fraction and lambda of spheres vs R: DEM and the pore network")
    def fig_trap(c):
        need(c)
        c.need_index()
        rows, P = comparison(c.s)
        if not rows:
            raise Unsupported("the index has no sphere (A = 1) group")
        R = np.array([r["R"] for r in rows])
        rp = np.array([float(p["R_perc"]) for p in P.values()])
        fig, axes = plt.subplots(1, 2, figsize=(7.0, 3.0))
        ax = axes[0]
        ax.errorbar(R, [r["dem_frac"] for r in rows], yerr=[r["dem_frac_err"] for r in rows], fmt="o", ms=3,
                    color="C0", label="DEM: arrested by $t_\\mathrm{end}$")
        ax.errorbar(R, [r["walk_frac"] for r in rows], yerr=[r["walk_frac_sd"] for r in rows], fmt="s-", ms=3,
                    color="C2", mfc="none", label="downward walk: stopped above %g $d_\\mathrm{L}$" % rows[0]["depth_cap"])
        ax.axvline(R_T, color="k", lw=0.8)
        ax.axvspan(rp.min(), rp.max(), color="C3", alpha=0.3, lw=0)
        ax.text(rp.max(), 0.5, r" $R_\mathrm{perc}$ (bottleneck)", fontsize=7, color="C3")
        ax.text(R_T, 0.9, r" $R_t$", fontsize=7)
        ax.set_xlabel(r"$R$")
        ax.set_ylabel("trapped fraction")
        ax.set_ylim(-0.03, 1.03)
        ax.legend(frameon=False, fontsize=6)
        ax = axes[1]
        lam = np.array([r["dem_lambda"] for r in rows])
        ok = np.isfinite(lam)
        ax.errorbar(R[ok], lam[ok], yerr=np.array([r["dem_lambda_err"] for r in rows])[ok], fmt="o", ms=3,
                    color="C0", label=r"DEM $\lambda$")
        wl = np.array([r["walk_lambda"] for r in rows])
        ok = np.isfinite(wl)
        ax.plot(R[ok], wl[ok], "s-", ms=3, color="C2", mfc="none", label=r"walk $\lambda_\mathrm{ml}$")
        ax.axvline(R_T, color="k", lw=0.8)
        ax.set_yscale("log")
        ax.set_xlabel(r"$R$")
        ax.set_ylabel(r"$\lambda/d_\mathrm{L}$")
        ax.legend(frameon=False, fontsize=6)
        rows_all = sorted(set(x for r in rows for x in r["task_rows"]))
        c.save(fig, "figP2_trapping_predicted", rows_all, "%d sphere groups, %d beds with pore networks; band: R_perc of the beds" % (
            len(rows), len(P)))
