"""What every figure reads: the registry of figures, the store and its /index (through the
package analysis/rodperc), the group masks and the caption line naming the store, its tasks and
rods."""
import os

import matplotlib.pyplot as plt
import numpy as np

from .style import fmt


class Unsupported(Exception):
    """The store cannot support this figure; the message says why."""


FIGURES = []


def figure(fid, what):
    def deco(fn):
        FIGURES.append((fid, what, fn))
        return fn
    return deco


def mu_values(table):
    """The friction coefficients of an index table (index version 3; older ones: mu = 0)."""
    return sorted(set(float(x) for x in table["mu"])) if "mu" in table else [0.0]


def rows_at_mu(table, mu):
    """The rows of an index table at one mu, every column cut alike."""
    if "mu" not in table or not len(table["mu"]):
        return table
    keep = np.asarray(table["mu"]) == mu
    return {k: np.asarray(v)[keep] for k, v in table.items()}


class Ctx:
    """The figures of the paper are drawn at one friction coefficient `mu` (the index never
    pools two): the one given, else 0 when the index has it, else the smallest. G, GN, TT and CR
    hold the rows at that mu; ALL_G and ALL_CR every mu, for the friction figures."""

    def __init__(self, store, out, R=None, rodperc=None, mu=None):
        self.s = store
        self.out = out
        self.rodperc = rodperc
        self.written, self.unsupported = [], []
        self.idx = store.index
        self.ALL_G = self.idx.table("groups") if self.idx else {}
        self.ALL_CR = self.idx.table("critical") if self.idx else {}
        self.mus = mu_values(self.ALL_G) if self.ALL_G else [0.0]
        if mu is not None and not any(m == mu for m in self.mus):
            raise ValueError("the index has no group at mu = %s (it has mu = %s)"
                             % (fmt(mu), ", ".join(fmt(m) for m in self.mus)))
        self.mu = mu if mu is not None else (0.0 if 0.0 in self.mus else self.mus[0])
        self.G = rows_at_mu(self.ALL_G, self.mu)
        self.GN = rows_at_mu(self.idx.table("groups_n"), self.mu) if self.idx else {}
        self.TT = rows_at_mu(self.idx.table("tasks"), self.mu) if self.idx else {}
        self.CR = rows_at_mu(self.ALL_CR, self.mu)
        self.R_p = float(self.idx.attrs.get("R_p", 4.5)) if self.idx else 4.5
        self.R_choice = R

    def need_index(self):
        if self.idx is None:
            raise Unsupported("the store has no /index (run: rodperc index %s)" % self.s.path)
        if len(self.G.get("R", [])) == 0:
            raise Unsupported("the index has no (R, L*) group (no finished task)")
        if "arrested" not in self.G or "regime" not in self.G:
            raise Unsupported("the index was written by an older rodperc (index_version %s, before arrests): "
                              "run rodperc index %s again" % (self.idx.attrs.get("index_version", "?"), self.s.path))

    def series_R(self, want=None):
        """R of the single-R figures: --R, else 7 when present (the paper's), else the R with the
        most groups satisfying `want`."""
        self.need_index()
        R = self.G["R"]
        ok = np.ones(len(R), bool) if want is None else want
        cands = np.unique(R[ok])
        if len(cands) == 0:
            return None
        if self.R_choice is not None:
            m = np.isclose(cands, self.R_choice)
            return float(cands[m][0]) if m.any() else None
        if np.isclose(cands, 7).any():
            return 7.0
        counts = [np.sum(ok & np.isclose(R, r)) for r in cands]
        return float(cands[int(np.argmax(counts))])

    def rows_of(self, group_rows, groups=None):
        """Task rows of groups (indices into `groups`, by default the groups at this mu, G)."""
        G = self.G if groups is None else groups
        out = []
        for g in np.atleast_1d(group_rows):
            out += [int(x) for x in str(G["task_rows"][int(g)]).split(";") if x != ""]
        return sorted(set(out))

    def caption(self, rows, extra=""):
        t = self.s.tasks
        rows = sorted(set(int(r) for r in rows))
        if not rows:
            return "store %s%s" % (self.s.name, "; " + extra if extra else "")
        Rs = sorted(set(float(t["R"][r]) for r in rows))
        Ls = sorted(set(float(t["Lstar"][r]) for r in rows))
        seeds = sorted(set(int(t["seed"][r]) for r in rows))
        rods = int(sum(int(t["n_rods"][r]) for r in rows))
        rtxt = ", ".join(fmt(r) for r in Rs)
        ltxt = (fmt(Ls[0]) if len(Ls) == 1 else "%s to %s (%d values)" % (fmt(Ls[0]), fmt(Ls[-1]), len(Ls)))
        mus = sorted(set(float(t["mu"][r]) for r in rows)) if "mu" in t else [0.0]
        mtxt = "" if mus == [0.0] else "; mu = " + ", ".join(fmt(m) for m in mus)
        s = "store %s: %d task%s (R = %s; L* = %s%s; seeds %s), %d rods" % (
            self.s.name, len(rows), "" if len(rows) == 1 else "s", rtxt, ltxt, mtxt,
            ",".join(str(x) for x in seeds), rods)
        return s + ("; " + extra if extra else "")

    def save(self, fig, fid, rows, extra=""):
        fig.text(0.5, 0.005, self.caption(rows, extra), ha="center", va="bottom", fontsize=5.5, wrap=True,
                 color="0.25")
        fig.tight_layout(rect=(0, 0.035, 1, 1))
        paths = []
        for ext in ("png", "pdf"):
            p = os.path.join(self.out, "%s.%s" % (fid, ext))
            fig.savefig(p)
            paths.append(p)
        plt.close(fig)
        self.written.append((fid, paths))


def group_mask(c, R=None, trapped=None, vp=False, rods_only=False):
    G = c.G
    m = np.ones(len(G["R"]), bool)
    if R is not None:
        m &= np.isclose(G["R"], R)
    if trapped is True:
        m &= G["arrested"] > 0
    if trapped is False:
        m &= G["arrested"] == 0
    if vp:
        m &= np.isfinite(G["vp_V"])
    if rods_only:
        m &= G["n"] != 1
    return m


def lstar_label(c, g):
    return r"$L_* = %s$, $A = %s$" % (fmt(c.G["Lstar"][g]), fmt(c.G["A"][g]))
