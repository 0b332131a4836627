"""Physics core, aerodynamics: the paper's discrete-time unsteady vortex lattice (Eqs. 7-11, 19-22).

Nothing in this package imports ROS.
"""
