#!/usr/bin/python3
"""Every figure of the paper that a rodperc store supports, as PNG and PDF.

    /usr/bin/python3 analysis/figures.py STORE --out DIR [--R R] [--rodperc BIN]

Reads the store (docs/store_layout.md) and its /index (docs/index.md; run `rodperc index STORE`
first: the fits, pooled tables and curves come from there). Each figure gets a caption line
naming the store, the tasks it shows and their number of rods. Figures the store cannot support
are listed on stdout and in DIR/unsupported.txt with the reason; DIR/figures.txt lists the ones
written. Python 3 with numpy, scipy, matplotlib (Agg) and h5py only.

This is the entry script; the figures live in the package analysis/figures/ (the context, the
store reading and captions in figures/context.py, one module per section of the paper), which
`import figures` finds before this file.

Figures (file names; the paper's figure in brackets):
  fig01a_pore_throat [1a], fig01b_bed [1b], fig01c_g_of_r [1c], fig01d_rods [1d],
  fig02_trapped_fraction [2], fig03_phase_diagram [3], fig04_trapped_orientation [4],
  fig05_trapped_contacts [5], fig06_stopping [6], fig07_zbar [7], fig08_vp_vs_n [8],
  fig09_vp_vs_A [9], fig10_vp_vs_Lstar [10], fig11_vp_vs_A_fixed_Lstar [11],
  fig12_Krot_Ktra [12], fig13_orientation_percolating [13], fig14_Z_vs_Lstar [14],
  fig15_contact_map [15], fig16_contact_angle_percolating [16], and
  figS1_trapped_Z (the Z = 5 claim: contacts and distinct bed spheres of trapped rods);
  figP1_throat_sizes and figP2_trapping_predicted (the pore network, analysis/pores_figures.py);
  figF1_friction_regime, figF2_friction_lambda, figF3_friction_vp, figF4_friction_orientation
  (every friction coefficient mu of the index; the others are drawn at one mu, --mu).

A rod's percolation ends at its arrest (docs/physics.md section 8): "trapped" in the captions
means arrested (trapped by the detector, or caged) at its arrest depth, as in the index
(docs/index.md); the regime (passing, trapping, undecided) is the index's `regime` column.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from figures import main  # noqa: E402  (the package analysis/figures)

if __name__ == "__main__":
    sys.exit(main())
