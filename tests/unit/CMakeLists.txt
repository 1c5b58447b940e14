# filled in by the unit tests
