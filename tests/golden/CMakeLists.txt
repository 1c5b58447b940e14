# filled in by the golden tests
