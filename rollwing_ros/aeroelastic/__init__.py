"""Physics core, aeroelasticity: torsion and roll equilibrium with dry friction (Eqs. 1-6, 12-18, 23-25).

Nothing in this package imports ROS.
"""
