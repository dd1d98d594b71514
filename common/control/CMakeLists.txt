# filled in by the control work
