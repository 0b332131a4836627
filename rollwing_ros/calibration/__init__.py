"""Calibration: rig parameters identified from recorded runs and from the paper's printed speeds.

The model is the paper's steady aeroelastic equilibrium with the stick rule (Eqs. 13, 15, 24-25,
rollwing_ros.aeroelastic.steady) and the twin's two friction moments (breakaway from rest,
sliding while rolling), evaluated in closed form along a sweep's path of airspeeds, never by time
marching. Modules: parameters (what can be fitted), stick_model (the model as a function of the
parameters), measurements (steady points and transition speeds from bags), speeds (the paper's
experimental speeds as a data file), fit (bounded least squares, confidence, separability),
forms (the candidate model forms: friction laws, the test procedure, the paper's 3-D
coefficients), posterior (MCMC with an estimated model discrepancy, prediction intervals),
crossval and prediction (fit on some runs, predict the others; leave-one-run-out and r = 0-only
folds), output and prediction_figure (calibration.json/.yaml/.md, figures). Whether the posterior's
intervals hold is measured on twin runs with known parameters by
rollwing_ros.shadow_replay.coverage (it runs the twin, so it lives above calibration).
"""
