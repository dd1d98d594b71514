# filled in by the station work
