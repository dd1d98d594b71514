# filled in by the plant work
