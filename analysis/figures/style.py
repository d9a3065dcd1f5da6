"""The look shared by every figure: matplotlib (Agg) settings, the paper's axis labels, number
formatting, colours, and the plotting helpers more than one figure uses."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

R_T = np.sqrt(3) / (2 - np.sqrt(3))  # 6.464: sphere trapping threshold (pore throat)
plt.rcParams.update({"font.size": 9, "axes.labelsize": 10, "legend.fontsize": 7, "figure.dpi": 100,
                     "savefig.dpi": 150, "mathtext.fontset": "cm"})

# Axis labels in the paper's notation.
L_Z = r"$z/d_\mathrm{L}$"
L_NTRAP = r"$N^\mathrm{trap}/N$"
L_LAMBDA = r"$\lambda/d_\mathrm{L}$"
L_LSTAR = r"$L_*$"
L_R = r"$R$"
L_A = r"$A$"
L_VP = r"$\tilde{v}_p$"
L_VPC = r"$\tilde{v}_p/\sqrt{R-R_p}$"
L_THETA = r"$\theta$ (deg)"
L_PR = r"$P_r(\theta)/\sin\theta$"
L_PC = r"$P_c(\theta)/\sin\theta$"
L_T = r"$t/\sqrt{d_\mathrm{L}/g}$"
L_DT = r"$\Delta t/\sqrt{d_\mathrm{L}/g}$"
L_DZ = r"$\Delta z/d_\mathrm{L}$"
L_ZBAR = r"$\bar{z}/d_\mathrm{L}$"
L_K = r"$K_\mathrm{rms}^\mathrm{rot}/K_\mathrm{rms}^\mathrm{tra}$"
L_Zm = r"$\langle Z \rangle$"
L_VZ = r"$\tilde{v}_z$"


def fmt(x, d=3):
    return ("%." + str(d) + "g") % x


def colours(n):
    cmap = plt.get_cmap("viridis")
    return [cmap(0.05 + 0.85 * i / max(1, n - 1)) for i in range(n)]


def pick(idx, k):
    """At most k of the indices, evenly spread."""
    idx = list(idx)
    if len(idx) <= k:
        return idx
    sel = np.unique(np.round(np.linspace(0, len(idx) - 1, k)).astype(int))
    return [idx[i] for i in sel]


def errorbars_per_R(ax, G, m, key, xkey="Lstar"):
    """One line with error bars per R of the groups table G: the groups of mask m, sorted by
    xkey, the column `key` against `xkey`, its error bars from the column `key`_err."""
    Rs = np.unique(G["R"][m])
    for col, R in zip(colours(len(Rs)), Rs):
        gs = sorted(np.flatnonzero(m & np.isclose(G["R"], R)), key=lambda g: G[xkey][g])
        ax.errorbar(G[xkey][gs], G[key][gs], yerr=G[key + "_err"][gs], fmt="o-", ms=4, color=col, capsize=2,
                    label=r"$R = %s$" % fmt(R))
