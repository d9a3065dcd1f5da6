"""Every figure of the paper that a rodperc store supports (the command line: analysis/figures.py).

    context      the registry (`figure`, FIGURES), Ctx (store, /index tables, captions), masks
    style        matplotlib settings, the paper's axis labels, fmt, colours, shared plot helpers
    bed          fig01a-d          trapping     fig02-fig05       stopping     fig06
    velocity     fig07-fig12       orientation  fig13-fig16, figS1
    pores        figP1, figP2 (analysis/pores_figures.py)
    friction     figF1-figF4 (not in the paper: every mu of the index, docs/FRICTION.md)
    cli          main(argv)

A figure is a function of the context `c` decorated with @figure(id, what) in the module of its
section; it raises Unsupported(reason) when the store cannot support it and ends with
c.save(fig, id, task_rows, extra_caption). The sections are imported below in the order of the
paper, which is the order of the registry. The paper's figures are drawn at one friction
coefficient (Ctx.mu, figures.py --mu); the friction figures compare every mu.
"""
import os
import sys

# analysis/ itself: the package rodperc, render_bed.py and pores_figures.py live there.
_ANALYSIS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _ANALYSIS not in sys.path:
    sys.path.insert(0, _ANALYSIS)

from . import style  # noqa: E402,F401  (first: the Agg backend before any pyplot)
from .context import FIGURES, Ctx, Unsupported, figure  # noqa: E402
from . import bed, trapping, stopping, velocity, orientation, pores, friction  # noqa: E402,F401  (registration order)
from .cli import main  # noqa: E402

__all__ = ["FIGURES", "Ctx", "Unsupported", "figure", "main"]
