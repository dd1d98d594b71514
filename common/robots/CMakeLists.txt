# filled in by the robots work
