"""The results page (docs/results.md and its figures) from the run folders; the command is deploy/results.

collect  finds the newest completed run per scenario and reads its CSV/JSON files (by the schema's names)
tables   the markdown tables: what each seed reports beside our figures
plots    the figures, drawn by matplotlib
page     the page itself and the command line
schema   the run-folder schema (CSV column names, units) as common/runfolder declares it
"""
