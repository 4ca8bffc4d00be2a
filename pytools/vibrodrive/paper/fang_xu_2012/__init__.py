"""The reproduction of Fang & Xu (2012), "Dynamics of a three-module vibration-driven
system with non-symmetric Coulomb's dry friction": the paper's cases, its own RK4
method, the pipeline that runs everything, the figures, the claims and REPORT.md.

    python -m vibrodrive.paper.fang_xu_2012 [--quick] [--out DIR]
"""
