"""The pore network (figP1_throat_sizes, figP2_trapping_predicted): the figures live in
analysis/pores_figures.py, beside the geometry-vs-DEM comparison that scripts/pores_vs_dem.py
prints; they need `rodperc pores STORE --write`."""
import pores_figures

from .context import Unsupported, figure

pores_figures.register(figure, Unsupported)
