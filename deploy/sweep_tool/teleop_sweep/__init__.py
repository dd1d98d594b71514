"""Delay sweeps (docs/sweeps.md); the command is deploy/sweep.

spec      the sweep file: loading, validation with file:line: field errors, expansion into points
variant   one point's scenario, from the base scenario
runner    runs the points (lockstep in parallel, real-time spot checks over namespace hosts), resumes
rows      a point's row from its summary.json, the stability verdict, the boundaries, CSV/JSON
progress  the progress bar / lines
plots     the SVG figures (matplotlib)
cli       the command line and the printed table
"""
