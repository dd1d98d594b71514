# filled in by the launcher work
